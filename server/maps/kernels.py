"""Numba kernels behind ``server.maps.fast``: the working fields' sums, cell by cell.

Every total is built with the same float operations, in the same order, as the numpy reference
in ``server.maps.fields`` and ``server.maps.elements``, so the values agree bit for bit. The
speed comes from skipping work whose result is known: a personal region is only visited inside
the box its radius can reach (outside it adds exactly 0.0), and an occluder's shadow is only
tested inside the wedge it can cast from the ball.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import numpy.typing as npt

from server.maps.kernel_args import (
    W_ATTACK_DISH_SLOPE,
    W_ATTACK_ROBOT_HEIGHT,
    W_ATTACK_ROBOT_RADIUS,
    W_CLEAR_PATH_HEIGHT,
    W_CLEAR_PATH_RADIUS,
    W_DEFEND_DISH_SLOPE,
    W_DEFEND_HOME_HEIGHT,
    W_DEFEND_HOME_RADIUS,
    W_DEFEND_OPPONENT_HEIGHT,
    W_DEFEND_OPPONENT_RADIUS,
    W_KICK_CONTINUATION_GAIN,
    W_KICK_DISH_SLOPE,
    W_KICK_OPPONENT_HEIGHT,
    W_KICK_OPPONENT_RADIUS,
)

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
Bools = npt.NDArray[np.bool_]

WEDGE_MIN_DISTANCE = 1.5
"""Occluders nearer the ball than this many radii cast shadows too wide for a wedge: test all."""


@nb.njit(cache=True)
def cones(
    xs: F64, ys: F64, grid: F64, points: F64, lo: int, hi: int, height: float, radius: float
) -> tuple[F64, I64]:
    """Personal regions of points[lo:hi], each stored only over its box of reachable cells.

    Returns the values (boxes concatenated, row-major) and per cone (iy0, iy1, ix0, ix1, start).
    """
    ny, nx = ys.shape[0], xs.shape[0]
    boxes = np.zeros((hi - lo, 5), dtype=np.int64)
    size = 0
    for j in range(lo, hi):
        cx, cy = points[j, 0], points[j, 1]
        box = boxes[j - lo]
        box[0] = max(0, math.floor((cy - radius - grid[1]) / grid[3]) - 1)
        box[1] = min(ny - 1, math.floor((cy + radius - grid[1]) / grid[3]) + 1)
        box[2] = max(0, math.floor((cx - radius - grid[0]) / grid[2]) - 1)
        box[3] = min(nx - 1, math.floor((cx + radius - grid[0]) / grid[2]) + 1)
        box[4] = size
        size += max(0, box[1] - box[0] + 1) * max(0, box[3] - box[2] + 1)
    values = np.zeros(size)
    for j in range(lo, hi):
        cx, cy = points[j, 0], points[j, 1]
        iy0, iy1, ix0, ix1, at = boxes[j - lo]
        for iy in range(iy0, iy1 + 1):
            dy = ys[iy] - cy
            for ix in range(ix0, ix1 + 1):
                dx = xs[ix] - cx
                values[at] = height * max(0.0, 1.0 - math.sqrt(dx * dx + dy * dy) / radius)
                at += 1
    return values, boxes


@nb.njit(cache=True)
def add_cone(acc: F64, values: F64, boxes: I64, j: int) -> None:
    iy0, iy1, ix0, ix1, at = boxes[j]
    for iy in range(iy0, iy1 + 1):
        for ix in range(ix0, ix1 + 1):
            acc[iy, ix] += values[at]
            at += 1


@nb.njit(cache=True)
def clear_cone(acc: F64, boxes: I64, j: int) -> None:
    iy0, iy1, ix0, ix1, _ = boxes[j]
    for iy in range(iy0, iy1 + 1):
        for ix in range(ix0, ix1 + 1):
            acc[iy, ix] = 0.0


@nb.njit(cache=True)
def _carry(running: F64, iy: int, ix: int, near_y: int, near_x: int, far_y: int, far_x: int,
           weight: float) -> None:  # fmt: skip
    carried = (1.0 - weight) * running[near_y, near_x] + weight * running[far_y, far_x]
    running[iy, ix] = max(running[iy, ix], carried)


@nb.njit(cache=True)
def running_max(field: F64, fiy: int, fix: int) -> F64:
    """High value continuation's running maximum (the reference's XDraw scheme), ring by ring
    outwards from the focal cell; each ring's four sides in their own loop."""
    ny, nx = field.shape
    running = field.copy()
    kmax = max(fiy, ny - 1 - fiy, fix, nx - 1 - fix)
    for k in range(1, kmax + 1):
        # Left and right sides (|dy| < k): the line back crosses the previous column exactly.
        for side in (-1, 1):
            ix = fix + side * k
            if ix < 0 or ix >= nx:
                continue
            for iy in range(max(0, fiy - k + 1), min(ny, fiy + k)):
                back_y = ((iy - fiy) * (k - 1)) / k
                low_y = math.floor(back_y)
                weight = back_y - low_y
                near_y = fiy + low_y
                far_y = near_y + 1 if weight > 0.0 else near_y
                _carry(running, iy, ix, near_y, ix - side, far_y, ix - side, weight)
        # Top and bottom rows (|dy| == k), corners included.
        for side in (-1, 1):
            iy = fiy + side * k
            if iy < 0 or iy >= ny:
                continue
            for ix in range(max(0, fix - k), min(nx, fix + k + 1)):
                dx = ix - fix
                back_x = (dx * (k - 1)) / k
                low_x = math.floor(back_x)
                if abs(dx) == k:  # a corner: the diagonal, exact on both axes
                    _carry(running, iy, ix, iy - side, fix + low_x, iy - side, fix + low_x, 0.0)
                    continue
                weight = back_x - low_x
                near_x = fix + low_x
                far_x = near_x + 1 if weight > 0.0 else near_x
                _carry(running, iy, ix, iy - side, near_x, iy - side, far_x, weight)
    return running


@nb.njit(cache=True)
def kick_to(
    xs: F64,
    ys: F64,
    grid: F64,
    base: F64,
    opponents: F64,
    bx: float,
    by: float,
    fiy: int,
    fix: int,
    w: F64,
    totals: F64,
    keep: bool,
) -> tuple[int, int]:
    """Algorithm 2's lowest cell: base + opponent regions, high value continuation from the
    ball, then the distance from the ball."""
    ny, nx = base.shape
    values, boxes = cones(
        xs,
        ys,
        grid,
        opponents,
        0,
        opponents.shape[0],
        w[W_KICK_OPPONENT_HEIGHT],
        w[W_KICK_OPPONENT_RADIUS],
    )
    so_far = np.zeros((ny, nx))
    for j in range(opponents.shape[0]):
        add_cone(so_far, values, boxes, j)
    for iy in range(ny):
        for ix in range(nx):
            so_far[iy, ix] = base[iy, ix] + so_far[iy, ix]
    running = running_max(so_far, fiy, fix)
    gain, slope = w[W_KICK_CONTINUATION_GAIN], w[W_KICK_DISH_SLOPE]
    best, best_iy, best_ix = math.inf, 0, 0
    for iy in range(ny):
        dy = ys[iy] - by
        for ix in range(nx):
            dx = xs[ix] - bx
            total = (so_far[iy, ix] + gain * running[iy, ix]) + slope * math.sqrt(dx * dx + dy * dy)
            if keep:
                totals[0, iy, ix] = total
            if total < best:
                best, best_iy, best_ix = total, iy, ix
    return best_iy, best_ix


@nb.njit(cache=True)
def _occludes(xs: F64, ys: F64, ix: int, iy: int, bx: float, by: float, wx: float, wy: float,
              r2: float) -> bool:  # fmt: skip
    """The reference's exact test: does the segment ball->cell pass within r of the occluder?"""
    tcx = xs[ix] - bx
    tcy = ys[iy] - by
    length2 = tcx * tcx + tcy * tcy
    along = 0.0
    if length2 > 0.0:
        along = min(max((wx * tcx + wy * tcy) / length2, 0.0), 1.0)
    mx = along * tcx - wx
    my = along * tcy - wy
    occluded: bool = mx * mx + my * my < r2
    return occluded


@nb.njit(cache=True)
def shadow(out: Bools, j: int, count: npt.NDArray[np.int32], xs: F64, ys: F64, grid: F64,
           bx: float, by: float, ox: float, oy: float, radius: float) -> None:  # fmt: skip
    """Mark in out[j] the cells an occluder hides from the ball (and count them), testing only
    inside its wedge: the cone from the ball tangent to the occluder's circle, a band of cells
    per column (or row), widened by a cell each way. Only the band's bounds are approximate; every
    cell in it gets the reference's exact test, so the result is the reference's."""
    ny, nx = out.shape[1], out.shape[2]
    wx, wy = ox - bx, oy - by
    d = math.sqrt(wx * wx + wy * wy)
    r2 = radius * radius
    if d <= WEDGE_MIN_DISTANCE * radius:
        for iy in range(ny):
            for ix in range(nx):
                if _occludes(xs, ys, ix, iy, bx, by, wx, wy, r2):
                    out[j, iy, ix] = True
                    count[iy, ix] += 1
        return
    sin_a = radius / d
    cos_a = math.sqrt(1.0 - sin_a * sin_a)
    ux, uy = wx / d, wy / d
    t1x, t1y = ux * cos_a - uy * sin_a, ux * sin_a + uy * cos_a
    t2x, t2y = ux * cos_a + uy * sin_a, -ux * sin_a + uy * cos_a
    # A segment from the ball that passes within r of the occluder is at least d - r long; the
    # band is widened by a cell each way, so compare against (d - r - cell diagonal) squared.
    reach = max(0.0, d - radius - math.sqrt(grid[2] * grid[2] + grid[3] * grid[3]))
    reach2 = reach * reach
    if abs(wx) >= abs(wy):  # the wedge opens along x: a band of rows in each column beyond
        sign = 1.0 if wx > 0 else -1.0
        slope1, slope2, per_row = t1y / t1x, t2y / t2x, 1.0 / grid[3]
        for ix in range(nx):
            s = xs[ix] - bx
            if s * sign <= -grid[2]:
                continue
            y1, y2 = by + s * slope1, by + s * slope2
            if s * s + max((y1 - by) ** 2, (y2 - by) ** 2) < reach2:
                continue  # every cell of this band is nearer the ball than the occluder's edge
            iy0 = max(0, math.floor((min(y1, y2) - grid[1]) * per_row) - 1)
            iy1 = min(ny - 1, math.floor((max(y1, y2) - grid[1]) * per_row) + 1)
            for iy in range(iy0, iy1 + 1):
                if _occludes(xs, ys, ix, iy, bx, by, wx, wy, r2):
                    out[j, iy, ix] = True
                    count[iy, ix] += 1
    else:  # the wedge opens along y: a band of columns in each row beyond
        sign = 1.0 if wy > 0 else -1.0
        slope1, slope2, per_column = t1x / t1y, t2x / t2y, 1.0 / grid[2]
        for iy in range(ny):
            s = ys[iy] - by
            if s * sign <= -grid[3]:
                continue
            x1, x2 = bx + s * slope1, bx + s * slope2
            if s * s + max((x1 - bx) ** 2, (x2 - bx) ** 2) < reach2:
                continue
            ix0 = max(0, math.floor((min(x1, x2) - grid[0]) * per_column) - 1)
            ix1 = min(nx - 1, math.floor((max(x1, x2) - grid[0]) * per_column) + 1)
            for ix in range(ix0, ix1 + 1):
                if _occludes(xs, ys, ix, iy, bx, by, wx, wy, r2):
                    out[j, iy, ix] = True
                    count[iy, ix] += 1


@nb.njit(cache=True)
def attack_goto(
    xs: F64,
    ys: F64,
    grid: F64,
    base: F64,
    masks: F64,
    points: F64,
    focal: I64,
    roles: I64,
    bx: float,
    by: float,
    w: F64,
    cells: I64,
    totals: F64,
    keep: bool,
) -> None:
    """Algorithm 3's lowest cell for each focal robot (rows 1.. of ``cells``)."""
    ny, nx = base.shape
    n = points.shape[0]
    values, boxes = cones(
        xs, ys, grid, points, 0, n, w[W_ATTACK_ROBOT_HEIGHT], w[W_ATTACK_ROBOT_RADIUS]
    )
    shadows = np.zeros((n, ny, nx), dtype=np.bool_)
    count = np.zeros((ny, nx), dtype=np.int32)
    for j in range(n):
        shadow(
            shadows,
            j,
            count,
            xs,
            ys,
            grid,
            bx,
            by,
            points[j, 0],
            points[j, 1],
            w[W_CLEAR_PATH_RADIUS],
        )
    regions = np.zeros((ny, nx))
    path_height, slope = w[W_CLEAR_PATH_HEIGHT], w[W_ATTACK_DISH_SLOPE]
    for f in range(focal.shape[0]):
        i = focal[f]
        for j in range(n):
            if j != i:
                add_cone(regions, values, boxes, j)
        role = roles[f]
        fx, fy = points[i, 0], points[i, 1]
        best = math.inf
        for iy in range(ny):
            dy = ys[iy] - fy
            for ix in range(nx):
                dx = xs[ix] - fx
                total = base[iy, ix] + regions[iy, ix]
                total = total + masks[role, iy, ix]
                total = total + (path_height if count[iy, ix] - shadows[i, iy, ix] > 0 else 0.0)
                total = total + slope * math.sqrt(dx * dx + dy * dy)
                if keep:
                    totals[f + 1, iy, ix] = total
                if total < best:
                    best = total
                    cells[f + 1, 0], cells[f + 1, 1] = iy, ix
        _reset(regions, boxes)


@nb.njit(cache=True)
def _reset(regions: F64, boxes: I64) -> None:
    """Zero the regions buffer for the next focal robot: box by box when the boxes cover less
    than the grid, else all at once (a memset beats clearing overlapping boxes)."""
    covered = 0
    for j in range(boxes.shape[0]):
        covered += (boxes[j, 1] - boxes[j, 0] + 1) * (boxes[j, 3] - boxes[j, 2] + 1)
    if covered >= regions.size:
        regions[:] = 0.0
        return
    for j in range(boxes.shape[0]):
        clear_cone(regions, boxes, j)


@nb.njit(cache=True)
def defend_goto(
    xs: F64,
    ys: F64,
    grid: F64,
    base: F64,
    points: F64,
    n_home: int,
    focal: I64,
    w: F64,
    cells: I64,
    totals: F64,
    keep: bool,
) -> None:
    """Algorithm 4's highest cell for each focal robot (rows 1.. of ``cells``)."""
    ny, nx = base.shape
    n = points.shape[0]
    opp_values, opp_boxes = cones(
        xs, ys, grid, points, n_home, n, w[W_DEFEND_OPPONENT_HEIGHT], w[W_DEFEND_OPPONENT_RADIUS]
    )
    with_opponents = np.zeros((ny, nx))
    for j in range(n - n_home):
        add_cone(with_opponents, opp_values, opp_boxes, j)
    for iy in range(ny):
        for ix in range(nx):
            with_opponents[iy, ix] = base[iy, ix] + with_opponents[iy, ix]
    values, boxes = cones(
        xs, ys, grid, points, 0, n_home, w[W_DEFEND_HOME_HEIGHT], w[W_DEFEND_HOME_RADIUS]
    )
    regions = np.zeros((ny, nx))
    slope = w[W_DEFEND_DISH_SLOPE]
    for f in range(focal.shape[0]):
        i = focal[f]
        for j in range(n_home):
            if j != i:
                add_cone(regions, values, boxes, j)
        fx, fy = points[i, 0], points[i, 1]
        best = -math.inf
        for iy in range(ny):
            dy = ys[iy] - fy
            for ix in range(nx):
                dx = xs[ix] - fx
                total = with_opponents[iy, ix] + regions[iy, ix]
                total = total + slope * math.sqrt(dx * dx + dy * dy)
                if keep:
                    totals[f + 1, iy, ix] = total
                if total > best:
                    best = total
                    cells[f + 1, 0], cells[f + 1, 1] = iy, ix
        _reset(regions, boxes)


@nb.njit(cache=True)
def plan_cells(
    xs: F64,
    ys: F64,
    grid: F64,
    base: F64,
    masks: F64,
    points: F64,
    n_home: int,
    focal: I64,
    roles: I64,
    bx: float,
    by: float,
    fiy: int,
    fix: int,
    kick: bool,
    attack: bool,
    w: F64,
    totals: F64,
    keep: bool,
) -> I64:
    """Row 0: the kick-to cell; row 1 + f: focal robot f's attack or defend cell. With ``keep``,
    each working field's total also goes to ``totals`` (one grid per row)."""
    cells = np.zeros((focal.shape[0] + 1, 2), dtype=np.int64)
    if kick:
        cells[0, 0], cells[0, 1] = kick_to(
            xs, ys, grid, base, points[n_home:], bx, by, fiy, fix, w, totals, keep
        )
    if focal.shape[0] > 0:
        if attack:
            attack_goto(
                xs, ys, grid, base, masks, points, focal, roles, bx, by, w, cells, totals, keep
            )
        else:
            defend_goto(xs, ys, grid, base, points, n_home, focal, w, cells, totals, keep)
    return cells

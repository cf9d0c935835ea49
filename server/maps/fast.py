"""The fast path: numba kernels for the kick-to, attack and defend working fields.

They compute, per cell, exactly the sums of ``server.maps.fields`` in the same order (so the
floats match bit for bit and the chosen cells are the same), but skip the work whose result is
known: personal regions are only visited inside their radius, and a robot's shadow from the ball
is only tested inside the wedge it can cast. tests/maps/test_fast_equals_reference.py proves the
equality on random worlds.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numba as nb
import numpy as np
import numpy.typing as npt

from server.field import FieldSpec, Grid64
from server.maps import elements as el
from server.maps.fields import intercept_towards_home_goal, keep_out_of_goal_area
from server.maps.params import Params
from server.world import Mode, Role, WorldState

Point = tuple[float, float]
F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
_WEDGE_MIN_DISTANCE = 1.5
"""Occluders nearer the ball than this many radii cast wide shadows: test the whole grid."""


_ROLE_INDEX = {role: i for i, role in enumerate(el.ROLE_ORDER)}


@lru_cache(maxsize=16)
def _centre_lists(spec: FieldSpec) -> tuple[list[float], list[float]]:
    x_m, y_m = spec.cell_centres()
    return x_m[0, :].tolist(), y_m[:, 0].tolist()


@lru_cache(maxsize=16)
def _static(spec: FieldSpec, params: Params) -> tuple[F64, F64, Grid64, Grid64, F64, F64]:
    """Everything fixed for a parameter set: cell centres, the base field, every role's mask,
    the grid geometry and the kernel's weights."""
    x_m, y_m = spec.cell_centres()
    masks = np.stack([el.position_mask(spec, role, params) for role in el.ROLE_ORDER])
    grid = np.array(
        [-spec.half_length_m, -spec.half_width_m, spec.cell_w_m, spec.cell_h_m], dtype=np.float64
    )
    weights = np.array(
        [
            params.kick_opponent_height,
            params.kick_opponent_radius_m,
            params.kick_continuation_gain,
            params.kick_dish_slope_per_m,
            params.attack_robot_height,
            params.attack_robot_radius_m,
            params.clear_path_height,
            params.clear_path_radius_m,
            params.attack_dish_slope_per_m,
            params.defend_opponent_height,
            params.defend_opponent_radius_m,
            -params.defend_home_height,
            params.defend_home_radius_m,
            -params.defend_dish_slope_per_m,
        ],
        dtype=np.float64,
    )
    return (
        np.ascontiguousarray(x_m[0, :]),
        np.ascontiguousarray(y_m[:, 0]),
        np.ascontiguousarray(el.base_field(spec, params)),
        masks,
        grid,
        weights,
    )


_NO_TOTALS = np.zeros((1, 1, 1))


def plan_targets(
    world: WorldState,
    ball: Point,
    params: Params,
    kicker: int | None,
    mode: Mode,
    totals: Grid64 | None = None,
) -> tuple[Point, dict[int, Point]]:
    """The kicker's kick-to target and every other field robot's go-to target.

    ``totals``, if given, must be shaped (1 + number of go-to robots, ny, nx): it receives the
    kick-to field and each go-to robot's field (in world order), for comparison with the
    reference."""
    spec = world.field
    if totals is not None and totals.shape != (1 + _goto_count(world, kicker), *spec.shape):
        raise ValueError(f"totals must be shaped (1 + go-to robots, ny, nx), got {totals.shape}")
    xs, ys, base, masks, grid, weights = _static(spec, params)
    home = world.home
    points = np.array(
        [(r.x_m, r.y_m) for r in home] + [(o.x_m, o.y_m) for o in world.opponents],
        dtype=np.float64,
    ).reshape(-1, 2)
    focal = [i for i, r in enumerate(home) if r.role is not Role.GOALIE and r.id != kicker]
    roles = [_ROLE_INDEX[home[i].role] for i in focal]
    focal_iy, focal_ix = spec.cell_of(*ball)
    cells = _plan_kernel(
        xs,
        ys,
        grid,
        base,
        masks,
        points,
        len(home),
        np.array(focal, dtype=np.int64),
        np.array(roles, dtype=np.int64),
        ball[0],
        ball[1],
        focal_iy,
        focal_ix,
        kicker is not None,
        mode is Mode.ATTACK,
        weights,
        _NO_TOTALS if totals is None else totals,
        totals is not None,
    )
    x_list, y_list = _centre_lists(spec)
    chosen = cells.tolist()
    kick_target = (x_list[chosen[0][1]], y_list[chosen[0][0]])
    targets: dict[int, Point] = {}
    for n, i in enumerate(focal, start=1):
        point = (x_list[chosen[n][1]], y_list[chosen[n][0]])
        if mode is Mode.ATTACK:
            targets[home[i].id] = keep_out_of_goal_area(spec, point, params)
        else:
            targets[home[i].id] = intercept_towards_home_goal(spec, point, params)
    return kick_target, targets


def _goto_count(world: WorldState, kicker: int | None) -> int:
    return sum(1 for r in world.home if r.role is not Role.GOALIE and r.id != kicker)


@nb.njit(cache=True)
def _add_region(
    acc: Grid64, xs: F64, ys: F64, grid: F64, cx: float, cy: float, height: float, radius: float
) -> None:
    ny, nx = acc.shape
    ix0 = max(0, math.floor((cx - radius - grid[0]) / grid[2]) - 1)
    ix1 = min(nx - 1, math.floor((cx + radius - grid[0]) / grid[2]) + 1)
    iy0 = max(0, math.floor((cy - radius - grid[1]) / grid[3]) - 1)
    iy1 = min(ny - 1, math.floor((cy + radius - grid[1]) / grid[3]) + 1)
    for iy in range(iy0, iy1 + 1):
        dy = ys[iy] - cy
        for ix in range(ix0, ix1 + 1):
            dx = xs[ix] - cx
            d = math.sqrt(dx * dx + dy * dy)
            acc[iy, ix] += height * max(0.0, 1.0 - d / radius)


@nb.njit(cache=True)
def _running_max(field: Grid64, fiy: int, fix: int) -> Grid64:
    """High value continuation's running maximum, ring by ring outwards, carried along each
    cell's line of sight from the previous ring by interpolation (as the reference)."""
    ny, nx = field.shape
    running = field.copy()
    kmax = max(fiy, ny - 1 - fiy, fix, nx - 1 - fix)
    for k in range(1, kmax + 1):
        for iy in range(max(0, fiy - k), min(ny, fiy + k + 1)):
            dy = iy - fiy
            step = 1 if abs(dy) == k else 2 * k
            back_y = (dy * (k - 1)) / k
            low_y = math.floor(back_y)
            for ix in range(fix - k, fix + k + 1, step):
                if ix < 0 or ix >= nx:
                    continue
                dx = ix - fix
                back_x = (dx * (k - 1)) / k
                low_x = math.floor(back_x)
                along_x = abs(dx) >= abs(dy)
                weight = (back_y - low_y) if along_x else (back_x - low_x)
                near_y = fiy + low_y
                near_x = fix + low_x
                far_y = near_y + 1 if (along_x and weight > 0.0) else near_y
                far_x = near_x + 1 if ((not along_x) and weight > 0.0) else near_x
                carried = (1.0 - weight) * running[near_y, near_x] + weight * running[far_y, far_x]
                running[iy, ix] = max(running[iy, ix], carried)
    return running


@nb.njit(cache=True)
def _kick_to(
    xs: F64,
    ys: F64,
    grid: F64,
    base: Grid64,
    opponents: F64,
    bx: float,
    by: float,
    fiy: int,
    fix: int,
    height: float,
    radius: float,
    gain: float,
    slope: float,
    totals: Grid64,
    keep: bool,
) -> tuple[int, int]:
    ny, nx = base.shape
    regions = np.zeros((ny, nx))
    for j in range(opponents.shape[0]):
        _add_region(regions, xs, ys, grid, opponents[j, 0], opponents[j, 1], height, radius)
    so_far = base + regions
    running = _running_max(so_far, fiy, fix)
    best = math.inf
    best_iy, best_ix = 0, 0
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
def _occludes(
    xs: F64, ys: F64, ix: int, iy: int, bx: float, by: float, wx: float, wy: float, r2: float
) -> bool:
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
def _shadow(
    out: npt.NDArray[np.bool_], xs: F64, ys: F64, grid: F64, bx: float, by: float, ox: float,
    oy: float, radius: float,
) -> None:  # fmt: skip
    """Mark the cells an occluder hides from the ball, testing only inside its wedge."""
    ny, nx = out.shape
    wx, wy = ox - bx, oy - by
    d = math.sqrt(wx * wx + wy * wy)
    r2 = radius * radius
    if d <= _WEDGE_MIN_DISTANCE * radius:
        for iy in range(ny):
            for ix in range(nx):
                out[iy, ix] = _occludes(xs, ys, ix, iy, bx, by, wx, wy, r2)
        return
    sin_a = radius / d
    cos_a = math.sqrt(1.0 - sin_a * sin_a)
    ux, uy = wx / d, wy / d
    t1x, t1y = ux * cos_a - uy * sin_a, ux * sin_a + uy * cos_a
    t2x, t2y = ux * cos_a + uy * sin_a, -ux * sin_a + uy * cos_a
    if abs(wx) >= abs(wy):  # the wedge opens along x: a band of rows in each column beyond
        sign = 1.0 if wx > 0 else -1.0
        for ix in range(nx):
            s = xs[ix] - bx
            if s * sign <= -grid[2]:
                continue
            y1, y2 = by + s * t1y / t1x, by + s * t2y / t2x
            iy0 = max(0, math.floor((min(y1, y2) - grid[1]) / grid[3]) - 1)
            iy1 = min(ny - 1, math.floor((max(y1, y2) - grid[1]) / grid[3]) + 1)
            for iy in range(iy0, iy1 + 1):
                out[iy, ix] = _occludes(xs, ys, ix, iy, bx, by, wx, wy, r2)
    else:  # the wedge opens along y: a band of columns in each row beyond
        sign = 1.0 if wy > 0 else -1.0
        for iy in range(ny):
            s = ys[iy] - by
            if s * sign <= -grid[3]:
                continue
            x1, x2 = bx + s * t1x / t1y, bx + s * t2x / t2y
            ix0 = max(0, math.floor((min(x1, x2) - grid[0]) / grid[2]) - 1)
            ix1 = min(nx - 1, math.floor((max(x1, x2) - grid[0]) / grid[2]) + 1)
            for ix in range(ix0, ix1 + 1):
                out[iy, ix] = _occludes(xs, ys, ix, iy, bx, by, wx, wy, r2)


@nb.njit(cache=True)
def _cones(
    xs: F64, ys: F64, grid: F64, points: F64, lo: int, hi: int, height: float, radius: float
) -> tuple[Grid64, I64]:
    """Each point's personal region (points[lo:hi]), and the box of cells it can touch."""
    ny, nx = ys.shape[0], xs.shape[0]
    cones = np.zeros((hi - lo, ny, nx))
    boxes = np.zeros((hi - lo, 4), dtype=np.int64)
    for j in range(lo, hi):
        cx, cy = points[j, 0], points[j, 1]
        box = boxes[j - lo]
        box[0] = max(0, math.floor((cy - radius - grid[1]) / grid[3]) - 1)
        box[1] = min(ny - 1, math.floor((cy + radius - grid[1]) / grid[3]) + 1)
        box[2] = max(0, math.floor((cx - radius - grid[0]) / grid[2]) - 1)
        box[3] = min(nx - 1, math.floor((cx + radius - grid[0]) / grid[2]) + 1)
        for iy in range(box[0], box[1] + 1):
            dy = ys[iy] - cy
            for ix in range(box[2], box[3] + 1):
                dx = xs[ix] - cx
                d = math.sqrt(dx * dx + dy * dy)
                cones[j - lo, iy, ix] = height * max(0.0, 1.0 - d / radius)
    return cones, boxes


@nb.njit(cache=True)
def _add_cone(acc: Grid64, cones: Grid64, boxes: I64, j: int) -> None:
    box = boxes[j]
    for iy in range(box[0], box[1] + 1):
        for ix in range(box[2], box[3] + 1):
            acc[iy, ix] += cones[j, iy, ix]


@nb.njit(cache=True)
def _plan_kernel(
    xs: F64,
    ys: F64,
    grid: F64,
    base: Grid64,
    masks: Grid64,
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
    totals: Grid64,
    keep: bool,
) -> I64:
    """Row 0: the kick-to cell; row 1 + f: focal robot f's attack or defend cell.

    With ``keep``, each working field's total is also written to ``totals`` (one grid per row),
    so tests can compare fields with the reference; the hot path passes a dummy."""
    ny, nx = base.shape
    n = points.shape[0]
    cells = np.zeros((focal.shape[0] + 1, 2), dtype=np.int64)
    if kick:
        opponents = points[n_home:]
        cells[0, 0], cells[0, 1] = _kick_to(
            xs, ys, grid, base, opponents, bx, by, fiy, fix, w[0], w[1], w[2], w[3], totals, keep
        )
    if focal.shape[0] == 0:
        return cells
    if attack:
        cones, boxes = _cones(xs, ys, grid, points, 0, n, w[4], w[5])
        shadows = np.zeros((n, ny, nx), dtype=np.bool_)
        count = np.zeros((ny, nx), dtype=np.int64)
        for j in range(n):
            _shadow(shadows[j], xs, ys, grid, bx, by, points[j, 0], points[j, 1], w[7])
            count += shadows[j]
    else:
        cones, boxes = _cones(xs, ys, grid, points, 0, n_home, w[11], w[12])
        opp_cones, opp_boxes = _cones(xs, ys, grid, points, n_home, n, w[9], w[10])
        opp_regions = np.zeros((ny, nx))
        for j in range(n - n_home):
            _add_cone(opp_regions, opp_cones, opp_boxes, j)
    for f in range(focal.shape[0]):
        i = focal[f]
        regions = np.zeros((ny, nx))
        for j in range(cones.shape[0]):
            if j != i:
                _add_cone(regions, cones, boxes, j)
        fx, fy = points[i, 0], points[i, 1]
        best = math.inf if attack else -math.inf
        for iy in range(ny):
            dy = ys[iy] - fy
            for ix in range(nx):
                dx = xs[ix] - fx
                if attack:
                    occluded = count[iy, ix] - shadows[i, iy, ix] > 0
                    total = base[iy, ix] + regions[iy, ix]
                    total = total + masks[roles[f], iy, ix]
                    total = total + (w[6] if occluded else 0.0)
                    total = total + w[8] * math.sqrt(dx * dx + dy * dy)
                    better = total < best
                else:
                    total = base[iy, ix] + opp_regions[iy, ix]
                    total = total + regions[iy, ix]
                    total = total + w[13] * math.sqrt(dx * dx + dy * dy)
                    better = total > best
                if keep:
                    totals[f + 1, iy, ix] = total
                if better:
                    best = total
                    cells[f + 1, 0], cells[f + 1, 1] = iy, ix
    return cells

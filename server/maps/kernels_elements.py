"""Numba kernels for the construction elements behind ``server.maps.kernels``: personal
regions over the box their radius reaches, high value continuation's running maximum, and each
occluder's shadow tested inside its wedge.

Each computes the reference's values (``server.maps.elements``) with the same float operations,
so the working fields agree bit for bit; the speed comes from skipping cells whose result is
known (outside a region's box it adds exactly 0.0; outside a wedge nothing is occluded).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import numpy.typing as npt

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


# Personal regions as discs: a cone per slot, stored row by row over the cells its circle can
# reach (a chord of the box ``cones`` stores, about half of it), so computing a region and adding
# it touch half the cells. A disc set is (values, spans, rows): slot j's values at
# values[j, start:], each of its rows rows[j, 0] <= iy <= rows[j, 1] as spans[j, iy - rows[j, 0]]
# = (ix0, ix1, start). A cell left out is one whose value is exactly zero (its centre more than
# a cell beyond the circle), so adding the spans gives the sums that adding whole grids gives
# (an accumulator that starts at +0.0 is never -0.0, so adding a signed zero never changes it).


@nb.njit(cache=True)
def disc_set(xs: F64, ys: F64, grid: F64, slots: int, radius: float) -> tuple[F64, I64, I64]:
    """Room for ``slots`` discs of ``radius`` (filled by ``stamp_disc``)."""
    rows = min(ys.shape[0], int(2.0 * radius / grid[3]) + 5)
    columns = min(xs.shape[0], int(2.0 * radius / grid[2]) + 5)
    values = np.empty((slots, rows * columns))
    return values, np.empty((slots, rows, 3), dtype=np.int64), np.zeros((slots, 2), dtype=np.int64)


@nb.njit(cache=True)
def stamp_disc(values: F64, spans: I64, rows: I64, j: int, xs: F64, ys: F64, grid: F64,
               cx: float, cy: float, height: float, radius: float) -> None:  # fmt: skip
    """Slot j: the personal region at (cx, cy), each value as ``cones`` computes it."""
    ny, nx = ys.shape[0], xs.shape[0]
    iy0 = max(0, math.floor((cy - radius - grid[1]) / grid[3]) - 1)
    iy1 = min(ny - 1, math.floor((cy + radius - grid[1]) / grid[3]) + 1)
    bx0 = max(0, math.floor((cx - radius - grid[0]) / grid[2]) - 1)
    bx1 = min(nx - 1, math.floor((cx + radius - grid[0]) / grid[2]) + 1)
    rows[j, 0], rows[j, 1] = iy0, iy1
    at = 0
    r2 = radius * radius
    # A cell whose squared distance exceeds ``outside`` is beyond the radius in exact arithmetic
    # (the factor outweighs r * r's rounding), so its sqrt rounds to at least the radius and
    # its value is exactly zero: it is left out.
    outside = r2 * (1.0 + 2.0**-50)
    for iy in range(iy0, iy1 + 1):
        dy = ys[iy] - cy
        dy2 = dy * dy
        # Half the chord at this row's centre, widened a cell each way, then trimmed to the
        # cells inside.
        half = math.sqrt(max(0.0, r2 - dy2))
        ix0 = max(bx0, math.floor((cx - half - grid[0]) / grid[2]) - 1)
        ix1 = min(bx1, math.floor((cx + half - grid[0]) / grid[2]) + 1)
        while ix0 <= ix1 and (xs[ix0] - cx) * (xs[ix0] - cx) + dy2 > outside:
            ix0 += 1
        while ix1 >= ix0 and (xs[ix1] - cx) * (xs[ix1] - cx) + dy2 > outside:
            ix1 -= 1
        span = spans[j, iy - iy0]
        span[0], span[1], span[2] = ix0, ix1, at
        for ix in range(ix0, ix1 + 1):
            dx = xs[ix] - cx
            values[j, at] = height * max(0.0, 1.0 - math.sqrt(dx * dx + dy * dy) / radius)
            at += 1


@nb.njit(cache=True)
def add_disc(acc: F64, values: F64, spans: I64, rows: I64, j: int) -> None:
    iy0 = rows[j, 0]
    for iy in range(iy0, rows[j, 1] + 1):
        ix0, ix1, at = spans[j, iy - iy0, 0], spans[j, iy - iy0, 1], spans[j, iy - iy0, 2]
        row = acc[iy]
        for ix in range(ix0, ix1 + 1):
            row[ix] += values[j, at + ix - ix0]


@nb.njit(cache=True)
def clear_disc(acc: F64, spans: I64, rows: I64, j: int) -> None:
    iy0 = rows[j, 0]
    for iy in range(iy0, rows[j, 1] + 1):
        row = acc[iy]
        for ix in range(spans[j, iy - iy0, 0], spans[j, iy - iy0, 1] + 1):
            row[ix] = 0.0


@nb.njit(cache=True)
def disc_cells(spans: I64, rows: I64, j: int) -> int:
    """How many cells slot j covers."""
    count = 0
    for k in range(rows[j, 1] - rows[j, 0] + 1):
        count += spans[j, k, 1] - spans[j, k, 0] + 1
    return count

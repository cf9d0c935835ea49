"""The six construction elements of MAPS (paper §3.4), each a named function returning a grid.

Every element is a float64 grid of shape (ny, nx), indexed [iy, ix], sampled at cell centres.
Low values attract and high values repel; working fields add elements together (§3.4: "The
elements are combined by addition"). This is the numpy reference: it favours reading like the
paper over speed, and the fast path in ``server.maps.fast`` is proven equal to it.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from server.field import BoolGrid, FieldSpec, Grid64
from server.maps.params import Params
from server.world import Role

Point = tuple[float, float]

# Each role's zone as (x_lo, x_hi, y_lo, y_hi) in fractions of the half length and half width
# (x = -1 is the home goal line, +y is the left touch line looking towards the opponent goal).
# The masks are zero inside a zone and rise to position_mask_height outside it (Figure 3).
ROLE_ZONES: dict[Role, tuple[float, float, float, float]] = {
    Role.GOALIE: (-1.0, -0.8, -0.5, 0.5),
    Role.DEFENDER: (-1.0, -0.1, -0.75, 0.75),
    Role.LEFT_WING: (-0.35, 1.0, 0.1, 1.0),
    Role.RIGHT_WING: (-0.35, 1.0, -1.0, -0.1),
    Role.CENTRE: (-0.25, 1.0, -0.45, 0.45),
}
ROLE_ORDER: tuple[Role, ...] = tuple(Role)


@lru_cache(maxsize=16)
def base_field(spec: FieldSpec, params: Params) -> Grid64:
    """Base field (Figure 2): a ramp falling to 0 at the opponent goal line, with the two
    opponent goal-line corners raised so that play is drawn to the goal mouth.

    It depends only on the field and the parameters, so it is computed once per parameter set
    (the grid is read-only)."""
    x_m, _ = spec.cell_centres()
    field = params.base_ramp_height * ((spec.half_length_m - x_m) / spec.length_m)
    for corner_y_m in (spec.half_width_m, -spec.half_width_m):
        field = field + personal_region(
            spec,
            (spec.half_length_m, corner_y_m),
            params.base_corner_height,
            params.base_corner_radius_m,
        )
    field.setflags(write=False)
    return field


@lru_cache(maxsize=128)
def personal_region(spec: FieldSpec, centre: Point, height: float, radius_m: float) -> Grid64:
    """Robot's personal region: a cone of ``height`` at ``centre`` falling to 0 at ``radius_m``.

    Positive heights repel, negative heights attract (§3.4, "Robot's Personal Regions").
    Memoised (read-only): every focal robot of a frame adds the same regions of the others."""
    x_m, y_m = spec.cell_centres()
    dx = x_m - centre[0]
    dy = y_m - centre[1]
    cone: Grid64 = height * np.maximum(0.0, 1.0 - np.sqrt(dx * dx + dy * dy) / radius_m)
    cone.setflags(write=False)
    return cone


def personal_regions(
    spec: FieldSpec, centres: Sequence[Point], height: float, radius_m: float
) -> Grid64:
    """The personal regions of several robots, added one robot at a time (in the given order)."""
    return add_in_order(spec, [personal_region(spec, c, height, radius_m) for c in centres])


def add_in_order(spec: FieldSpec, grids: Sequence[Grid64]) -> Grid64:
    """The sum of several grids, added one at a time from zero (the order fixes the rounding)."""
    total = np.zeros(spec.shape, dtype=np.float64)
    for grid in grids:
        total = total + grid
    return total


@lru_cache(maxsize=64)
def position_mask(spec: FieldSpec, role: Role, params: Params) -> Grid64:
    """Robot's field-position mask (Figure 3): 0 inside the role's zone, rising with distance
    outside it to ``position_mask_height`` at ``position_mask_falloff_m``. Cached and read-only,
    like the base field."""
    x_m, y_m = spec.cell_centres()
    x_lo, x_hi, y_lo, y_hi = ROLE_ZONES[role]
    out_x_m = np.maximum(
        np.maximum(x_lo * spec.half_length_m - x_m, 0.0), x_m - x_hi * spec.half_length_m
    )
    out_y_m = np.maximum(
        np.maximum(y_lo * spec.half_width_m - y_m, 0.0), y_m - y_hi * spec.half_width_m
    )
    outside_m = np.sqrt(out_x_m * out_x_m + out_y_m * out_y_m)
    mask: Grid64 = params.position_mask_height * np.minimum(
        1.0, outside_m / params.position_mask_falloff_m
    )
    mask.setflags(write=False)
    return mask


def occluded_from_ball(
    spec: FieldSpec, ball: Point, occluders: Sequence[Point], radius_m: float
) -> BoolGrid:
    """Cells whose line of sight to the ball passes within ``radius_m`` of an occluder: the
    cells at and beyond each occluder, seen from the ball."""
    occluded: BoolGrid = np.zeros(spec.shape, dtype=np.bool_)
    for occluder in occluders:
        occluded = occluded | shadow_from_ball(spec, ball, occluder, radius_m)
    return occluded


@lru_cache(maxsize=128)
def shadow_from_ball(spec: FieldSpec, ball: Point, occluder: Point, radius_m: float) -> BoolGrid:
    """One occluder's shadow: the cells whose segment to the ball passes within ``radius_m`` of
    it. Memoised (read-only), like the personal regions."""
    x_m, y_m = spec.cell_centres()
    to_cell_x = x_m - ball[0]
    to_cell_y = y_m - ball[1]
    length2 = to_cell_x * to_cell_x + to_cell_y * to_cell_y
    safe_length2 = np.where(length2 > 0.0, length2, 1.0)
    to_occ_x = occluder[0] - ball[0]
    to_occ_y = occluder[1] - ball[1]
    # The point of the segment ball->cell nearest the occluder, as a fraction along it.
    along = (to_occ_x * to_cell_x + to_occ_y * to_cell_y) / safe_length2
    along = np.where(length2 > 0.0, np.minimum(np.maximum(along, 0.0), 1.0), 0.0)
    miss_x = along * to_cell_x - to_occ_x
    miss_y = along * to_cell_y - to_occ_y
    shadow: BoolGrid = miss_x * miss_x + miss_y * miss_y < radius_m * radius_m
    shadow.setflags(write=False)
    return shadow


def clear_path_to_ball(
    spec: FieldSpec, ball: Point, occluders: Sequence[Point], height: float, radius_m: float
) -> Grid64:
    """Clear path to the ball (Figure 4): a plateau of ``height`` on every occluded cell."""
    plateau: Grid64 = np.where(occluded_from_ball(spec, ball, occluders, radius_m), height, 0.0)
    return plateau


def distance_from(spec: FieldSpec, focal: Point, slope_per_m: float) -> Grid64:
    """The distance from a point, times a slope: a cone, lowest (0) there. Action selection
    reads it at unit slope, in metres."""
    return slope_per_m * _distance_from(spec, focal)


def dish(spec: FieldSpec, focal: Point, per_m2: float, slope_per_m: float = 0.0) -> Grid64:
    """Distance from current position (Figure 5): "a field-wide virtual dish", lowest (0) at the
    focal point and rising with the square of the distance.

    A bowl rather than a cone, so that against the base field's linear ramp the best distance
    (ramp slope / (2 * per_m2)) moves smoothly with either weight; a cone against a ramp is all
    or nothing at equal slopes (docs/planner.md, "No weight is a cliff"). ``slope_per_m`` adds a
    cone (the kick-to field's, docs/planner.md "Where a kick goes")."""
    x_m, y_m = spec.cell_centres()
    dx = x_m - focal[0]
    dy = y_m - focal[1]
    d2 = dx * dx + dy * dy
    if slope_per_m == 0.0:
        bowl: Grid64 = per_m2 * d2
        return bowl
    cone_bowl: Grid64 = per_m2 * d2 + slope_per_m * np.sqrt(d2)
    return cone_bowl


def short_kick(spec: FieldSpec, focal: Point, height: float, radius_m: float) -> Grid64:
    """Too short a kick: a cone of ``height`` at the focal point falling to 0 at ``radius_m``
    (a personal region's shape, not memoised: the ball moves every frame)."""
    cone: Grid64 = height * np.maximum(0.0, 1.0 - _distance_from(spec, focal) / radius_m)
    return cone


def kick_back(spec: FieldSpec, focal: Point, height: float) -> Grid64:
    """A kick back: ``height`` times how far the line from the focal point to a cell points
    back towards the home goal line (the cosine of its angle from straight back; 0 for a line
    level or forward). The kicker kicks at full speed, so the line is what matters, not the
    distance."""
    x_m, y_m = spec.cell_centres()
    dx = x_m - focal[0]
    dy = y_m - focal[1]
    distance = np.sqrt(dx * dx + dy * dy)
    safe = np.where(distance > 0.0, distance, 1.0)
    back: Grid64 = height * np.where(distance > 0.0, np.maximum(0.0, -dx / safe), 0.0)
    return back


def high_value_continuation(field: Grid64, spec: FieldSpec, focal: Point, gain: float) -> Grid64:
    """High value continuation: outwards from the focal object to the field's boundary, each cell
    gets the highest value met on its line of sight from the focal cell (itself included).

    Returns the contribution to add: ``gain`` times that running maximum. The line of sight is
    walked ring by ring (Chebyshev distance from the focal cell): a cell's running maximum is its
    own value or the one carried from the point where its straight line back to the focal cell
    crosses the previous ring, interpolated between the two cells that bracket that point (the
    XDraw viewshed scheme). Interpolating keeps every line straight; taking the nearest cell
    instead would bend lines towards the axes and diagonals by several cells.
    """
    ny, nx = field.shape
    order, starts, near, far, weight = line_of_sight_rings(field.shape, spec.cell_of(*focal))
    running = field.ravel().copy()
    own = running[order]
    keep = 1.0 - weight
    for ring in range(1, len(starts) - 1):
        sl = slice(starts[ring], starts[ring + 1])
        carried = keep[sl] * running[near[sl]] + weight[sl] * running[far[sl]]
        running[order[sl]] = np.maximum(own[sl], carried)
    contribution: Grid64 = gain * running.reshape(ny, nx)
    return contribution


@lru_cache(maxsize=32)
def line_of_sight_rings(
    shape: tuple[int, int], focal_cell: tuple[int, int]
) -> tuple[
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    Grid64,
]:
    """The cells (flat indices) in ring order outwards from the focal cell, where each ring
    starts in that order, and for each cell (in that order) the two cells of the previous ring
    that bracket its line of sight back to the focal cell, with the weight of the second.

    Pure geometry of the grid and the focal cell, so it is memoised (read-only arrays): the
    ball stays in one cell for several frames of a match."""
    nx = shape[1]
    focal_iy, focal_ix = focal_cell
    iy, ix = np.indices(shape)
    dy = (iy - focal_iy).ravel()
    dx = (ix - focal_ix).ravel()
    ring = np.maximum(np.abs(dx), np.abs(dy))
    k = np.maximum(ring, 1)
    # Where the line back to the focal cell crosses ring k - 1, relative to the focal cell.
    back_y = dy * (k - 1) / k
    back_x = dx * (k - 1) / k
    along_x = np.abs(dx) >= np.abs(dy)  # x dominates: the crossing is exact in x, between rows
    low_y = np.floor(back_y)
    low_x = np.floor(back_x)
    weight = np.where(along_x, back_y - low_y, back_x - low_x)
    near_y = focal_iy + low_y.astype(np.int64)
    near_x = focal_ix + low_x.astype(np.int64)
    far_y = np.where(along_x & (weight > 0.0), near_y + 1, near_y)
    far_x = np.where(~along_x & (weight > 0.0), near_x + 1, near_x)
    near = near_y * nx + near_x
    far = far_y * nx + far_x
    order = np.argsort(ring, kind="stable")
    starts = np.searchsorted(ring[order], np.arange(int(ring.max()) + 2))
    rings = (order, starts, near[order], far[order], weight[order])
    for array in rings:
        array.setflags(write=False)
    return rings


def _distance_from(spec: FieldSpec, point: Point) -> Grid64:
    x_m, y_m = spec.cell_centres()
    dx = x_m - point[0]
    dy = y_m - point[1]
    distance: Grid64 = np.sqrt(dx * dx + dy * dy)
    return distance

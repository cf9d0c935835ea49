"""The fast path: the kick-to, attack and defend working fields by numba kernels.

This module turns a world into the kernels' arrays and their chosen cells back into targets; the
kernels (``server.maps.kernels``) compute exactly the sums of the numpy reference in the same
order, so the chosen cells are the same. tests/maps/test_fast_equals_reference.py proves the
equality on random worlds.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import numpy.typing as npt

from server.field import FieldSpec, Grid64
from server.maps import elements as el
from server.maps import kernels
from server.maps.goalie import goalie_plan
from server.maps.kernel_args import kernel_arrays
from server.maps.params import Params
from server.maps.team import first_placed
from server.world import Ball, Mode, Role, WorldState

Point = tuple[float, float]
F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]


_ROLE_INDEX = {role: i for i, role in enumerate(el.ROLE_ORDER)}


FrameStatic = tuple[F64, F64, Grid64, Grid64, F64, F64, F64]


@lru_cache(maxsize=16)
def _static(spec: FieldSpec, params: Params) -> FrameStatic:
    """Everything fixed for a field and parameter set: cell centres, the base field, every
    role's mask, the grid geometry, and the kernels' weight and control arrays."""
    x_m, y_m = spec.cell_centres()
    masks = np.stack([el.position_mask(spec, role, params) for role in el.ROLE_ORDER])
    grid = np.array(
        [-spec.half_length_m, -spec.half_width_m, spec.cell_w_m, spec.cell_h_m], dtype=np.float64
    )
    weights, control = kernel_arrays(spec, params)
    return (
        np.ascontiguousarray(x_m[0, :]),
        np.ascontiguousarray(y_m[:, 0]),
        np.ascontiguousarray(el.base_field(spec, params)),
        masks,
        grid,
        weights,
        control,
    )


_last_static: list[tuple[FieldSpec, Params, FrameStatic]] = []
"""The last parameter set's arrays, found by identity: a match plans with one parameter set for
many frames, and hashing a Params every frame costs more than the rest of the look-up."""


def frame_static(spec: FieldSpec, params: Params) -> FrameStatic:
    """``_static`` for the hot path, the last parameter set found by identity first."""
    if _last_static and _last_static[0][0] is spec and _last_static[0][1] is params:
        return _last_static[0][2]
    found = _static(spec, params)
    _last_static[:] = [(spec, params, found)]
    return found


_NO_TOTALS = np.zeros((1, 1, 1))


def plan_targets(
    world: WorldState,
    ball: Point,
    params: Params,
    kicker: int | None,
    mode: Mode,
    totals: Grid64 | None = None,
) -> tuple[Point, dict[int, Point]]:
    """The kicker's kick-to target and every other field robot's go-to target, handed out in
    turn as ``server.maps.team`` does (the goalie placed at its own target first).

    ``totals``, if given, must be shaped (1 + number of go-to robots, ny, nx): it receives the
    kick-to field and each go-to robot's field (in world order), for comparison with the
    reference."""
    spec = world.field
    if totals is not None and totals.shape != (1 + _goto_count(world, kicker), *spec.shape):
        raise ValueError(f"totals must be shaped (1 + go-to robots, ny, nx), got {totals.shape}")
    xs, ys, base, masks, grid, weights, control = _static(spec, params)
    home = world.home
    points = np.array(
        [(r.x_m, r.y_m) for r in home] + [(o.x_m, o.y_m) for o in world.opponents],
        dtype=np.float64,
    ).reshape(-1, 2)
    goalie = next((r for r in home if r.role is Role.GOALIE), None)
    goalie_plan_ = None if goalie is None else goalie_plan(spec, goalie, Ball(*ball), params)
    placed_at = first_placed(ball, goalie_plan_, kicker)
    placed = points[: len(home)].copy()
    is_placed = np.zeros(len(home), dtype=np.bool_)
    taken = np.zeros((len(home) + 1, 2))
    for i, robot in enumerate(home):
        if robot.id in placed_at:
            placed[i] = placed_at[robot.id]
            is_placed[i] = True
    for n, point in enumerate(placed_at.values()):
        taken[n] = point
    focal = [i for i, r in enumerate(home) if r.role is not Role.GOALIE and r.id != kicker]
    roles = [_ROLE_INDEX[home[i].role] for i in focal]
    focal_iy, focal_ix = spec.cell_of(*ball)
    kicker_at = next((i for i, r in enumerate(home) if r.id == kicker), -1)
    _, targets = kernels.plan_cells(
        xs, ys, grid, base, masks, points, len(home),
        np.array(focal, dtype=np.int64), np.array(roles, dtype=np.int64),
        ball[0], ball[1], focal_iy, focal_ix, kicker_at, mode is Mode.ATTACK,
        placed, is_placed, taken, len(placed_at), weights, control,
        _NO_TOTALS if totals is None else totals, totals is not None,
    )  # fmt: skip
    rows = targets.tolist()
    goto = {home[i].id: (rows[n][0], rows[n][1]) for n, i in enumerate(focal, start=1)}
    return (rows[0][0], rows[0][1]), goto


def _goto_count(world: WorldState, kicker: int | None) -> int:
    return sum(1 for r in world.home if r.role is not Role.GOALIE and r.id != kicker)

"""Algorithm 1 in numba: the fast path's whole frame in one call (kicker, ball control, the
working fields' choices, the defence intercepts, the goalie).

Every decision repeats the reference's (``server.maps.control``, ``fields``, ``goalie``) with
the same float operations, so the plans are identical; tests/maps/test_fast_equals_reference.py
proves it on random worlds and planner memories. Only the hot path lives here: a world without
the ball, and inspection, stay with the reference.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from server.maps.kernel_args import (
    C_APPROACHING,
    C_AREA_DEPTH,
    C_AREA_HALF_WIDTH,
    C_GAIN,
    C_GOAL_REACH,
    C_GOALIE_DEPTH,
    C_HALF_LENGTH,
    C_HALF_WIDTH,
    C_KICKER_HYSTERESIS,
    C_LOSE,
)
from server.maps.kernels import plan_cells
from server.maps.kernels_elements import F64

HALT, GOTO, KICK = 0, 1, 2
ATTACK, DEFEND = 0, 1


@nb.njit(cache=True)
def _goalie(bx: float, by: float, bvx: float, bvy: float, c: F64) -> tuple[int, float, float]:
    line_x = -c[C_HALF_LENGTH] + c[C_GOALIE_DEPTH]
    if bx < -c[C_HALF_LENGTH] + c[C_AREA_DEPTH] and abs(by) < c[C_AREA_HALF_WIDTH]:
        side = math.copysign(1.0, by) if by != 0 else 1.0
        return KICK, 0.0, side * c[C_HALF_WIDTH] * 0.6
    guard = by
    if bvx < -c[C_APPROACHING] and bx > line_x:
        guard = by + bvy * ((line_x - bx) / bvx)
    return GOTO, line_x, min(max(guard, -c[C_GOAL_REACH]), c[C_GOAL_REACH])


@nb.njit(cache=True)
def algorithm1(
    xs: F64,
    ys: F64,
    grid: F64,
    base: F64,
    masks: F64,
    table: F64,
    n_home: int,
    goalie_role: int,
    bx: float,
    by: float,
    bvx: float,
    bvy: float,
    previous_kicker: int,
    previous_mode: int,
    w: F64,
    c: F64,
) -> tuple[F64, int, int]:
    """One frame: a row per home robot (command, target x, target y), the kicker's id (-1: none;
    the goalie's when it clears) and the mode. ``table`` has a row per robot, home robots first:
    x, y, role index, id, kicker penalty (opponents' last three unused). ``previous_*`` are -1
    with no memory."""
    out = np.zeros((n_home, 3))
    points = table[:, :2].copy()
    roles = np.empty(n_home, dtype=np.int64)
    ids = np.empty(n_home, dtype=np.int64)
    for i in range(n_home):
        roles[i], ids[i] = int(table[i, 2]), int(table[i, 3])
    ny, nx = base.shape
    # The ball's cell, exactly as FieldSpec.cell_of computes it (clamped to the grid).
    fix = min(max(math.floor((bx + c[C_HALF_LENGTH]) / grid[2]), 0), nx - 1)
    fiy = min(max(math.floor((by + c[C_HALF_WIDTH]) / grid[3]), 0), ny - 1)
    best_value, kicker, kicker_at = math.inf, -1, -1
    d_us = math.inf
    for i in range(n_home):
        if roles[i] == goalie_role:
            continue
        dx, dy = points[i, 0] - bx, points[i, 1] - by
        distance = math.sqrt(dx * dx + dy * dy)
        d_us = min(d_us, distance)
        value = distance + table[i, 4] if table[i, 4] != 0.0 else distance
        value = value - c[C_KICKER_HYSTERESIS] if ids[i] == previous_kicker else value
        if kicker < 0 or value < best_value or (value == best_value and ids[i] < kicker):
            best_value, kicker, kicker_at = value, ids[i], i
    d_them = math.inf
    for j in range(n_home, points.shape[0]):
        dx, dy = points[j, 0] - bx, points[j, 1] - by
        d_them = min(d_them, math.sqrt(dx * dx + dy * dy))
    if kicker < 0:
        mode = DEFEND
    elif previous_mode == ATTACK:
        mode = DEFEND if d_us > d_them + c[C_LOSE] else ATTACK
    elif previous_mode == DEFEND:
        mode = ATTACK if d_us < d_them - c[C_GAIN] else DEFEND
    else:
        mode = ATTACK if d_us <= d_them else DEFEND
    # The goalie first: when it clears the ball from its area it is the one kicker, and the
    # field robot nearest the ball supports instead (it may not enter the area).
    placed = points[:n_home].copy()
    is_placed = np.zeros(n_home, dtype=np.bool_)
    taken = np.zeros((n_home + 1, 2))
    n_taken = 0
    plan_kicker = kicker
    for i in range(n_home):
        if roles[i] == goalie_role:
            out[i, 0], out[i, 1], out[i, 2] = _goalie(bx, by, bvx, bvy, c)
            if out[i, 0] == KICK:
                kicker, kicker_at, plan_kicker = -1, -1, ids[i]
                placed[i, 0], placed[i, 1] = bx, by
            else:
                placed[i, 0], placed[i, 1] = out[i, 1], out[i, 2]
            is_placed[i] = True
            taken[n_taken, 0], taken[n_taken, 1] = placed[i, 0], placed[i, 1]
            n_taken += 1
    if kicker_at >= 0:
        placed[kicker_at, 0], placed[kicker_at, 1] = bx, by
        is_placed[kicker_at] = True
        taken[n_taken, 0], taken[n_taken, 1] = bx, by
        n_taken += 1
    count = 0
    for i in range(n_home):
        if roles[i] != goalie_role and i != kicker_at:
            count += 1
    focal = np.empty(count, dtype=np.int64)
    focal_roles = np.empty(count, dtype=np.int64)
    count = 0
    for i in range(n_home):
        if roles[i] != goalie_role and i != kicker_at:
            focal[count], focal_roles[count] = i, roles[i]
            count += 1
    no_totals = np.zeros((1, 1, 1))
    _, targets = plan_cells(
        xs, ys, grid, base, masks, points, n_home, focal, focal_roles, bx, by, fiy, fix,
        kicker_at, mode == ATTACK, placed, is_placed, taken, n_taken, w, c, no_totals, False,
    )  # fmt: skip
    if kicker_at >= 0:
        out[kicker_at, 0], out[kicker_at, 1], out[kicker_at, 2] = KICK, targets[0, 0], targets[0, 1]
    for f in range(focal.shape[0]):
        out[focal[f], 0], out[focal[f], 1], out[focal[f], 2] = (
            GOTO,
            targets[f + 1, 0],
            targets[f + 1, 1],
        )
    return out, plan_kicker, mode

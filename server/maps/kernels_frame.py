"""The fast path's whole frame in one numba call: the health monitor, the "are the held roles
still best?" check of reallocation, and Algorithm 1 (``server.maps.kernels_plan``).

Each step repeats the reference's (``server.maps.health.monitor``, ``server.maps.roles``) in the
same float operations and the same order, so health, roles and plans are the reference's;
tests/maps/test_fast_equals_reference.py plays sequences on both paths and compares every frame.
When the held roles are not certainly best the call stops before planning and says so: the
reference's assignment (scipy's solver) decides, and ``algorithm1`` plans with its roles.

Watches travel as two arrays, a row per home robot: ``WI_*`` integers and ``WF_*`` floats. The
same rows carry what the planner remembers of the robot besides its watch (the role it holds and
what it was told), so a frame takes two arrays in and gives two out (each array numba hands back
to Python costs as much as a stage of the plan).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import numpy.typing as npt

from server.maps.health import (
    CONTACT_M,
    COOLDOWN_NS,
    FAIL_NS,
    GOAL_M,
    KICK_CLOSE_M,
    KICK_NS,
    PROGRESS_M,
    SUSPECT_NS,
    TELEPORT_M,
    UNSEEN_NS,
    WALL_M,
)
from server.maps.kernel_args import C_HALF_LENGTH, C_HALF_WIDTH
from server.maps.kernels_elements import F64, I64
from server.maps.kernels_plan import GOTO, HALT, KICK, algorithm1
from server.maps.kernels_roles import held_is_unique_optimum

# Health codes (``HEALTH_ORDER`` in ``server.maps.fast`` gives their RobotHealth).
OK, SUSPECT, LOCKED, FAILED, KICK_INEFFECTIVE = range(5)
# Integer columns: has a watch, health, anchor time, kicker since, cooldown until (the watch);
# the role held (a ``ROLE_ORDER`` index) and the command told (-1: nothing).
WI_HAS, WI_HEALTH, WI_ANCHOR_T, WI_KICK_SINCE, WI_COOLDOWN, WI_ROLE, WI_COMMAND, WI_COUNT = range(8)
WI_WATCH = WI_ROLE  # the watch's columns are those before
# Float columns: anchor x, y, last seen x, y, the kicker's best distance to the ball (the
# watch); the target told.
WF_ANCHOR_X, WF_ANCHOR_Y, WF_LAST_X, WF_LAST_Y, WF_KICK_BEST, WF_TARGET_X, WF_TARGET_Y, WF_COUNT = (
    range(8)
)
WF_WATCH = WF_TARGET_X
# Home robot columns: x, y, age (ns), id, input role (a ``ROLE_ORDER`` index).
H_X, H_Y, H_AGE, H_ID, H_ROLE, H_COUNT = range(6)
STRICT_M = 1e-9  # server.maps.roles.STRICT_M

I64s = npt.NDArray[np.int64]


@nb.njit(cache=True)
def _in_contact(home: F64, opponents: F64, i: int, x: float, y: float, c: F64) -> bool:
    """``health._in_contact``: a wall, or any other robot, ours or theirs, near."""
    if c[C_HALF_LENGTH] - abs(x) < WALL_M or c[C_HALF_WIDTH] - abs(y) < WALL_M:
        return True
    for j in range(home.shape[0]):
        if j != i and math.hypot(x - home[j, H_X], y - home[j, H_Y]) < CONTACT_M:
            return True
    for j in range(opponents.shape[0]):
        if math.hypot(x - opponents[j, 0], y - opponents[j, 1]) < CONTACT_M:
            return True
    return False


@nb.njit(cache=True)
def monitor(home: F64, opponents: F64, wi: I64, wf: F64, t_ns: int, restart: bool,
            has_ball: bool, bx: float, by: float, c: F64, oi: I64, of: F64) -> None:  # fmt: skip
    """``health.monitor`` on arrays: every robot's watch after this frame, into the watch
    columns of ``oi`` and ``of`` (``wi`` and ``wf`` are last frame's, with what it told)."""
    n = home.shape[0]
    for i in range(n):
        x, y = home[i, H_X], home[i, H_Y]
        fresh = restart or wi[i, WI_HAS] == 0
        if not fresh:
            fresh = math.hypot(x - wf[i, WF_LAST_X], y - wf[i, WF_LAST_Y]) > TELEPORT_M
        if fresh:
            oi[i, WI_HAS], oi[i, WI_HEALTH], oi[i, WI_ANCHOR_T] = 1, OK, t_ns
            oi[i, WI_KICK_SINCE], oi[i, WI_COOLDOWN] = -1, -1
            of[i, WF_ANCHOR_X], of[i, WF_ANCHOR_Y], of[i, WF_LAST_X], of[i, WF_LAST_Y] = x, y, x, y
            of[i, WF_KICK_BEST] = math.inf
            continue
        command = wi[i, WI_COMMAND]
        bax, bay, at = wf[i, WF_ANCHOR_X], wf[i, WF_ANCHOR_Y], wi[i, WI_ANCHOR_T]
        moved = math.hypot(x - bax, y - bay) >= PROGRESS_M
        ax, ay = bax, bay
        if command < 1:  # no command, or halt: nothing to make progress on
            ax, ay, at = x, y, t_ns
        else:
            has_goal, gx, gy = True, wf[i, WF_TARGET_X], wf[i, WF_TARGET_Y]
            if command == KICK:
                has_goal, gx, gy = has_ball, bx, by
            if not has_goal or math.hypot(x - gx, y - gy) <= GOAL_M or moved:
                ax, ay, at = x, y, t_ns
        stalled_ns = t_ns - at
        before = wi[i, WI_HEALTH]
        if before in (FAILED, LOCKED) and not moved:
            ax, ay, at = bax, bay, wi[i, WI_ANCHOR_T]
            health = before
        elif home[i, H_AGE] > UNSEEN_NS:
            health = FAILED
        elif stalled_ns >= FAIL_NS:
            health = LOCKED if _in_contact(home, opponents, i, x, y, c) else FAILED
        elif stalled_ns >= SUSPECT_NS:
            health = SUSPECT
        else:
            health = OK
        kick_since, kick_best = -1, math.inf
        if command == KICK and has_ball:
            dx, dy = x - bx, y - by
            distance = math.sqrt(dx * dx + dy * dy)  # as the reference: hypot's last bit differs
            kick_since, kick_best = wi[i, WI_KICK_SINCE], wf[i, WF_KICK_BEST]
            if kick_since < 0 or distance < kick_best - KICK_CLOSE_M:
                kick_since, kick_best = t_ns, distance
            if t_ns - kick_since >= KICK_NS and health in (OK, SUSPECT):
                health = KICK_INEFFECTIVE
        cooldown = wi[i, WI_COOLDOWN]
        if health in (LOCKED, FAILED, KICK_INEFFECTIVE):
            cooldown = t_ns + COOLDOWN_NS
        elif health == OK and t_ns < cooldown:
            health = SUSPECT
        oi[i, WI_HAS], oi[i, WI_HEALTH], oi[i, WI_ANCHOR_T] = 1, health, at
        oi[i, WI_KICK_SINCE], oi[i, WI_COOLDOWN] = kick_since, cooldown
        of[i, WF_ANCHOR_X], of[i, WF_ANCHOR_Y], of[i, WF_LAST_X], of[i, WF_LAST_Y] = ax, ay, x, y
        of[i, WF_KICK_BEST] = kick_best


@nb.njit(cache=True)
def held_is_best(home: F64, available: I64s, current: I64s, priority: I64s, anchors: F64,
                 goalie: int, bonus_m: float) -> bool:  # fmt: skip
    """``roles._held_is_best`` (the team built as ``roles.assign_roles`` builds it): would the
    assignment keep every available robot in the role it holds? Roles are ``ROLE_ORDER``
    indices; ``priority`` gives each its place in ``roles.PRIORITY``."""
    n = home.shape[0]
    n_avail = available.shape[0]
    # The team: the input roles in priority order, a goalie first if none, as many as available.
    team = np.empty(n + 1, dtype=np.int64)
    for i in range(n):
        team[i] = priority[int(home[i, H_ROLE])]
    team[:n] = np.sort(team[:n])
    size = n
    if n == 0 or team[0] != priority[goalie]:
        team[1 : n + 1] = team[:n].copy()
        team[0] = priority[goalie]
    size = min(size, n_avail)
    held = np.empty(n_avail, dtype=np.int64)
    for k in range(n_avail):
        held[k] = priority[current[available[k]]]
    held = np.sort(held)
    for k in range(n_avail):
        if k > 0 and held[k] == held[k - 1]:
            return False  # two robots hold one role
        if k >= size or held[k] != team[k]:
            return False
    if n_avail != size:
        return False
    keeper = -1
    for k in range(n_avail):
        if current[available[k]] == goalie:
            keeper = available[k]
    if keeper >= 0:
        gx, gy = anchors[goalie, 0], anchors[goalie, 1]
        kept = math.hypot(home[keeper, H_X] - gx, home[keeper, H_Y] - gy) - bonus_m
        for k in range(n_avail):
            r = available[k]
            if r != keeper and math.hypot(home[r, H_X] - gx, home[r, H_Y] - gy) <= kept:
                return False
    field = np.empty(n_avail, dtype=np.int64)
    m = 0
    for k in range(n_avail):
        if current[available[k]] != goalie:
            field[m] = available[k]
            m += 1
    cost = np.empty((m, m))
    for i in range(m):
        r = field[i]
        for j in range(m):
            point = current[field[j]]
            dx, dy = home[r, H_X] - anchors[point, 0], home[r, H_Y] - anchors[point, 1]
            cost[i, j] = math.hypot(dx, dy)
            if i == j:
                cost[i, j] = cost[i, j] - bonus_m
    strictly = True
    for i in range(m):
        for j in range(m):
            if j != i and not cost[i, j] > cost[i, i]:
                strictly = False
    if strictly:
        return True
    return held_is_unique_optimum(cost, STRICT_M)


@nb.njit(cache=True)
def _post(home: F64, i: int, anchors: F64) -> tuple[float, float]:
    """``planner._post``: a failed robot's role's formation point, or 0.25 m from it towards
    the centre spot when it stands there already."""
    x, y = home[i, H_X], home[i, H_Y]
    role = int(home[i, H_ROLE])
    px, py = anchors[role, 0], anchors[role, 1]
    if math.hypot(x - px, y - py) > 0.2:
        return px, py
    norm = math.hypot(x, y)
    if norm == 0.0:
        norm = 1.0
    return x - 0.25 * x / norm, y - 0.25 * y / norm


NEED_SOLVER = 1
"""``frame``'s status when the held roles may not be best: the reference's assignment decides
and ``plan_given`` plans with its roles."""


@nb.njit(cache=True)
def frame(xs: F64, ys: F64, grid: F64, base: F64, masks: F64, packed: F64, n_home: int,
          wi: I64, wf: F64, t_ns: int, restart: bool,
          bx: float, by: float, bvx: float, bvy: float, previous_kicker: int, previous_mode: int,
          reallocation: bool, penalty_m: float, bonus_m: float, priority: I64s, anchors: F64,
          goalie: int, w: F64, c: F64, oi: I64, of: F64) -> tuple[int, int, int, int]:  # fmt: skip
    """One frame with the ball seen: (status, the kicker's id, the mode, how many robots failed),
    and into ``oi`` and ``of`` every home robot's row of integers and floats: its watch, role and
    plan (arrays the caller makes: numba's own would cost more to hand back). Status 0:
    planned; with ``NEED_SOLVER`` only the watches (and a failed robot's post) are filled. A
    failed robot (with reallocation) keeps its input role and is sent to its post. ``packed``:
    ``n_home`` rows of ``H_COUNT`` columns, then the opponents' x, y; ``wi`` and ``wf`` are the
    rows of the frame before."""
    n = n_home
    home = packed[: n * H_COUNT].reshape(n, H_COUNT)
    opponents = packed[n * H_COUNT :].reshape(-1, 2)
    monitor(home, opponents, wi, wf, t_ns, restart, True, bx, by, c, oi, of)
    current = np.empty(n, dtype=np.int64)
    planned = np.empty(n, dtype=np.int64)
    n_planned = 0
    failed = 0
    for i in range(n):
        current[i] = wi[i, WI_ROLE]
        oi[i, WI_COMMAND], of[i, WF_TARGET_X], of[i, WF_TARGET_Y] = HALT, 0.0, 0.0
        if oi[i, WI_HEALTH] == FAILED:
            failed += 1
        if reallocation and oi[i, WI_HEALTH] == FAILED:
            oi[i, WI_ROLE], oi[i, WI_COMMAND] = int(home[i, H_ROLE]), GOTO
            of[i, WF_TARGET_X], of[i, WF_TARGET_Y] = _post(home, i, anchors)
        else:
            oi[i, WI_ROLE] = current[i] if reallocation else int(home[i, H_ROLE])
            planned[n_planned] = i
            n_planned += 1
    available = planned[:n_planned]
    if (
        reallocation
        and n_planned > 0
        and not held_is_best(home, available, current, priority, anchors, goalie, bonus_m)
    ):
        return NEED_SOLVER, -1, 0, failed
    kicker, mode = _plan(xs, ys, grid, base, masks, home, opponents, oi, of, available,
                         bx, by, bvx, bvy, previous_kicker, previous_mode, reallocation,
                         penalty_m, goalie, w, c)  # fmt: skip
    return 0, kicker, mode, failed


@nb.njit(cache=True)
def plan_given(xs: F64, ys: F64, grid: F64, base: F64, masks: F64, packed: F64, n_home: int,
               oi: I64, of: F64, roles: I64s, bx: float, by: float, bvx: float, bvy: float,
               previous_kicker: int, previous_mode: int, penalty_m: float, goalie: int, w: F64,
               c: F64) -> tuple[int, int]:  # fmt: skip
    """Algorithm 1 with the roles the reference's assignment gave (``roles``: a ``ROLE_ORDER``
    index per home robot, -1 for a robot left out), into ``frame``'s rows ``oi`` and ``of``
    (reallocation on): the kicker's id and the mode."""
    n = n_home
    home = packed[: n * H_COUNT].reshape(n, H_COUNT)
    opponents = packed[n * H_COUNT :].reshape(-1, 2)
    planned = np.empty(n, dtype=np.int64)
    n_planned = 0
    for i in range(n):
        if roles[i] >= 0:
            oi[i, WI_ROLE] = roles[i]
            planned[n_planned] = i
            n_planned += 1
    return _plan(xs, ys, grid, base, masks, home, opponents, oi, of, planned[:n_planned],
                 bx, by, bvx, bvy, previous_kicker, previous_mode, True, penalty_m, goalie, w,
                 c)  # fmt: skip


@nb.njit(cache=True)
def _plan(xs: F64, ys: F64, grid: F64, base: F64, masks: F64, home: F64, opponents: F64,
          oi: I64, of: F64, planned: I64s, bx: float, by: float, bvx: float, bvy: float,
          previous_kicker: int, previous_mode: int, reallocation: bool, penalty_m: float,
          goalie: int, w: F64, c: F64) -> tuple[int, int]:  # fmt: skip
    """Algorithm 1 for the ``planned`` robots in the roles ``oi`` gives them (a doubted robot's
    kick claim penalised with reallocation), their plans into ``oi`` and ``of``."""
    n_planned = planned.shape[0]
    table = np.zeros((n_planned + opponents.shape[0], 5))
    for k in range(n_planned):
        i = planned[k]
        table[k, 0], table[k, 1] = home[i, H_X], home[i, H_Y]
        table[k, 2], table[k, 3] = oi[i, WI_ROLE], home[i, H_ID]
        health = oi[i, WI_HEALTH]
        if reallocation and health in (SUSPECT, LOCKED, KICK_INEFFECTIVE):
            table[k, 4] = penalty_m
    for j in range(opponents.shape[0]):
        table[n_planned + j, 0], table[n_planned + j, 1] = opponents[j, 0], opponents[j, 1]
        table[n_planned + j, 2], table[n_planned + j, 3] = -1.0, -1.0
    out, kicker, mode = algorithm1(
        xs, ys, grid, base, masks, table, n_planned, goalie, bx, by, bvx, bvy,
        previous_kicker, previous_mode, w, c,
    )  # fmt: skip
    for k in range(n_planned):
        i = planned[k]
        oi[i, WI_COMMAND] = int(out[k, 0])
        of[i, WF_TARGET_X], of[i, WF_TARGET_Y] = out[k, 1], out[k, 2]
    return kicker, mode

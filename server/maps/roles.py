"""Reallocation (paper §4.1: "MAPS is not able to reallocate its task to the remaining
players"): roles rebuilt every frame from the robots available, the goal first.

A failed robot leaves every field (a dead defender's region no longer covers the opponent it
stopped marking); the roles of the team are shared among the robots left by an optimal
assignment (``scipy.optimize.linear_sum_assignment``) on the distance from each robot to each
role's formation point, less ``role_hysteresis_m`` for the role a robot already holds, so roles
do not flicker. The goalie's role is given first, to the available robot nearest the home goal
(or the one holding it). docs/planner.md, "RobotHealth and reallocation".
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from functools import lru_cache
from typing import cast

import numpy as np
import numpy.typing as npt

from server.field import FieldSpec
from server.maps.params import Params
from server.world import HomeRobot, RobotHealth, Role

Point = tuple[float, float]

# Where each role waits while the ball is unseen, in fractions of the half length and width;
# also the point a role is assigned by.
FORMATION: dict[Role, tuple[float, float]] = {
    Role.GOALIE: (-0.94, 0.0),
    Role.DEFENDER: (-0.55, 0.0),
    Role.LEFT_WING: (0.0, 0.5),
    Role.RIGHT_WING: (0.0, -0.5),
    Role.CENTRE: (0.2, 0.0),
}
PRIORITY: tuple[Role, ...] = (
    Role.GOALIE,
    Role.DEFENDER,
    Role.CENTRE,
    Role.LEFT_WING,
    Role.RIGHT_WING,
)
"""With fewer robots than roles, the last roles here are left empty."""


def formation_point(spec: FieldSpec, role: Role) -> Point:
    return anchors(spec)[role]


@lru_cache(maxsize=16)
def anchors(spec: FieldSpec) -> dict[Role, Point]:
    """Every role's formation point on this field (the points roles are assigned by)."""
    return {
        role: (fx * spec.half_length_m, fy * spec.half_width_m)
        for role, (fx, fy) in FORMATION.items()
    }


def assign_roles(
    spec: FieldSpec,
    home: tuple[HomeRobot, ...],
    health: Mapping[int, RobotHealth],
    held: Mapping[int, Role],
    params: Params,
    *,
    use_fast: bool = False,
    held_checked: bool = False,
) -> dict[int, Role]:
    """The role of every available (not failed) robot this frame.

    The team's roles are the input's (one per robot, a goalie added if it has none), in
    ``PRIORITY`` order, as many as there are robots available. ``held`` is last frame's
    assignment (a robot not in it holds its input role). ``use_fast`` checks the held roles with
    the numba kernel (the same answer; the reference's loop costs more than the rest of a fast
    plan); ``held_checked`` says the caller has found the held roles not certainly best already
    (the fast frame's kernel, which asks the same question), so the solver decides at once."""
    available = [r for r in home if health.get(r.id, RobotHealth.OK) is not RobotHealth.FAILED]
    if not available:
        return {}
    current = {r.id: held.get(r.id, r.role) for r in home}
    team = sorted((r.role for r in home), key=PRIORITY.index)
    if Role.GOALIE not in team:
        team.insert(0, Role.GOALIE)
        team.pop()  # the team keeps its size: the last role gives way to the goal
    team = team[: len(available)]
    points = anchors(spec)
    if not held_checked and _held_is_best(
        points, available, current, team, params.role_hysteresis_m, use_fast
    ):
        return {r.id: current[r.id] for r in available}
    roles: dict[int, Role] = {}
    if team and team[0] is Role.GOALIE:
        keeper = min(available, key=lambda r: (_cost(spec, r, Role.GOALIE, current, params), r.id))
        roles[keeper.id] = Role.GOALIE
        available = [r for r in available if r.id != keeper.id]
        team = team[1:]
    if not (available and team):
        return roles
    bonus = params.role_hysteresis_m
    matrix = np.array(
        [
            [
                math.hypot(r.x_m - points[role][0], r.y_m - points[role][1])
                - (bonus if current[r.id] is role else 0.0)
                for role in team
            ]
            for r in available
        ]
    )
    rows, columns = _solver()(matrix)
    for row, column in zip(rows.tolist(), columns.tolist(), strict=True):
        roles[available[row].id] = team[column]
    return roles


@lru_cache(maxsize=1)
def _solver() -> Callable[[npt.NDArray[np.float64]], tuple[npt.NDArray[np.intp], ...]]:
    """scipy's assignment solver, imported on first use: scipy.optimize is most of a one-shot
    plan's start-up, and a frame whose held roles are already best never needs it."""
    from scipy.optimize import linear_sum_assignment  # noqa: PLC0415

    return cast(
        Callable[[npt.NDArray[np.float64]], tuple[npt.NDArray[np.intp], ...]],
        linear_sum_assignment,
    )


def _cost(
    spec: FieldSpec, robot: HomeRobot, role: Role, current: Mapping[int, Role], params: Params
) -> float:
    x_m, y_m = formation_point(spec, role)
    keep = params.role_hysteresis_m if current[robot.id] is role else 0.0
    return math.dist((robot.x_m, robot.y_m), (x_m, y_m)) - keep


def _held_is_best(
    points: Mapping[Role, Point],
    available: list[HomeRobot],
    current: Mapping[int, Role],
    team: list[Role],
    bonus_m: float,
    use_fast: bool,
) -> bool:
    """True when the assignment below would keep every robot in its role, decided without it:
    each robot holds a distinct role of the team, no other robot is strictly nearer the goal
    than the goalie less its bonus, and the field robots' held roles beat every other way of
    sharing those roles among them by more than ``STRICT_M`` (then the solver, which has a
    unique optimum to find, would return them too). The usual frame."""
    roles = [current[r.id] for r in available]
    if len(set(roles)) != len(roles) or sorted(roles, key=PRIORITY.index) != team:
        return False
    keeper = next((r for r in available if current[r.id] is Role.GOALIE), None)
    if keeper is not None:
        gx, gy = points[Role.GOALIE]
        kept = math.hypot(keeper.x_m - gx, keeper.y_m - gy) - bonus_m
        for r in available:
            if r is not keeper and math.hypot(r.x_m - gx, r.y_m - gy) <= kept:
                return False
    field = [r for r in available if current[r.id] is not Role.GOALIE]
    held_points = [points[current[r.id]] for r in field]
    # cost[i][j]: robot i in robot j's role, as the solver's matrix has it (bonus on its own).
    cost = [
        [
            math.hypot(r.x_m - x_m, r.y_m - y_m) - (bonus_m if i == j else 0.0)
            for j, (x_m, y_m) in enumerate(held_points)
        ]
        for i, r in enumerate(field)
    ]
    if all(row[j] > row[i] for i, row in enumerate(cost) for j in range(len(row)) if j != i):
        return True  # every robot strictly best in its own role: no exchange can lower the total
    if use_fast:
        # Imported here, not at the top: the reference alone never loads numba.
        from server.maps.kernels_roles import held_is_unique_optimum  # noqa: PLC0415

        return bool(held_is_unique_optimum(np.array(cost, dtype=np.float64), STRICT_M))
    return _held_is_unique_optimum(cost)


STRICT_M = 1e-9
"""How much better than any other assignment the held one must be to skip the solver: far above
the solver's rounding, so the solver would return the held roles too."""


def _held_is_unique_optimum(cost: list[list[float]]) -> bool:
    """True when the identity (each robot in its held role) beats every other assignment of
    ``cost`` by more than ``STRICT_M``: no cycle of robots passing their roles on lowers or ties
    the total. Floyd-Warshall over the exchange graph (edge i to j: robot i takes j's role and
    gives up its own, weight ``cost[i][j] - cost[i][i]``), the diagonal its shortest cycle."""
    n = len(cost)
    inf = math.inf
    d = [[inf if i == j else cost[i][j] - cost[i][i] for j in range(n)] for i in range(n)]
    for k in range(n):
        dk = d[k]
        for i in range(n):
            dik = d[i][k]
            if dik == inf:
                continue
            di = d[i]
            for j in range(n):
                through = dik + dk[j]
                if through < di[j]:  # noqa: PLR1730 (min() is twice as slow in this hot loop)
                    di[j] = through
    return all(d[i][i] > STRICT_M for i in range(n))

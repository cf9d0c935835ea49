"""Reallocation (paper §4.1: "MAPS is not able to reallocate its task to the remaining
players"): roles rebuilt every frame from the robots available, the goal first.

A failed robot leaves every field (a dead defender's region no longer covers the opponent it
stopped marking); the roles of the team are shared among the robots left by an optimal
assignment (``scipy.optimize.linear_sum_assignment``) on the distance from each robot to each
role's formation point, less ``role_hysteresis_m`` for the role a robot already holds, so roles
do not flicker. The goalie's role is given first, to the available robot nearest the home goal
(or the one holding it). docs/planner.md, "Health and reallocation".
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from server.field import FieldSpec
from server.maps.params import Params
from server.world import Health, HomeRobot, Role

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
    fx, fy = FORMATION[role]
    return (fx * spec.half_length_m, fy * spec.half_width_m)


def assign_roles(
    spec: FieldSpec,
    home: tuple[HomeRobot, ...],
    health: Mapping[int, Health],
    held: Mapping[int, Role],
    params: Params,
) -> dict[int, Role]:
    """The role of every available (not failed) robot this frame.

    The team's roles are the input's (one per robot, a goalie added if it has none), in
    ``PRIORITY`` order, as many as there are robots available. ``held`` is last frame's
    assignment (a robot not in it holds its input role)."""
    available = [r for r in home if health.get(r.id, Health.OK) is not Health.FAILED]
    if not available:
        return {}
    current = {r.id: held.get(r.id, r.role) for r in home}
    team = sorted((r.role for r in home), key=PRIORITY.index)
    if Role.GOALIE not in team:
        team.insert(0, Role.GOALIE)
        team.pop()  # the team keeps its size: the last role gives way to the goal
    team = team[: len(available)]
    roles: dict[int, Role] = {}
    if team and team[0] is Role.GOALIE:
        keeper = min(available, key=lambda r: (_cost(spec, r, Role.GOALIE, current, params), r.id))
        roles[keeper.id] = Role.GOALIE
        available = [r for r in available if r.id != keeper.id]
        team = team[1:]
    if not (available and team):
        return roles
    at = np.array([(r.x_m, r.y_m) for r in available])
    anchors = np.array([formation_point(spec, role) for role in team])
    distance = np.sqrt(((at[:, None, :] - anchors[None, :, :]) ** 2).sum(axis=2))
    held_column = np.array(
        [next((k for k, role in enumerate(team) if role is current[r.id]), -1) for r in available]
    )
    holds = held_column >= 0
    matrix = distance - params.role_hysteresis_m * (
        np.arange(len(team))[None, :] == held_column[:, None]
    )
    if _held_is_optimal(matrix, held_column, holds, team):
        for robot, column in zip(available, held_column.tolist(), strict=True):
            roles[robot.id] = team[column]
        return roles
    # Imported here: scipy.optimize is most of a one-shot plan's start-up, and it is only
    # needed when the held roles might not be the best.
    from scipy.optimize import linear_sum_assignment  # noqa: PLC0415

    rows, columns = linear_sum_assignment(matrix)
    for row, column in zip(rows.tolist(), columns.tolist(), strict=True):
        roles[available[row].id] = team[column]
    return roles


def _cost(
    spec: FieldSpec, robot: HomeRobot, role: Role, current: Mapping[int, Role], params: Params
) -> float:
    x_m, y_m = formation_point(spec, role)
    keep = params.role_hysteresis_m if current[robot.id] is role else 0.0
    return math.dist((robot.x_m, robot.y_m), (x_m, y_m)) - keep


def _held_is_optimal(
    matrix: npt.NDArray[np.float64],
    held_column: npt.NDArray[np.int64],
    holds: npt.NDArray[np.bool_],
    team: list[Role],
) -> bool:
    """True when keeping every robot in its held role is an optimal assignment: each robot
    holds a distinct role of the team and no robot is better off in any other role (then no
    exchange of roles among several robots can lower the total either)."""
    if (
        not holds.all()
        or len(set(held_column.tolist())) != len(team)
        or len(team) != len(held_column)
    ):
        return False
    own = matrix[np.arange(len(held_column)), held_column]
    return bool((matrix >= own[:, None]).all())

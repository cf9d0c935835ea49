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
) -> dict[int, Role]:
    """The role of every available (not failed) robot this frame.

    The team's roles are the input's (one per robot, a goalie added if it has none), in
    ``PRIORITY`` order, as many as there are robots available. ``held`` is last frame's
    assignment (a robot not in it holds its input role)."""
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
    if _held_is_best(points, available, current, team, params.role_hysteresis_m):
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
) -> bool:
    """True when the assignment below would keep every robot in its role, decided without it:
    each robot holds a distinct role of the team, no other robot is strictly nearer the goal
    than the goalie less its bonus, and no robot is strictly better off in another role (then
    no exchange of roles among several robots can lower the total either). The usual frame."""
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
    others = [role for role in team if role is not Role.GOALIE]
    for r in available:
        own = current[r.id]
        if own is Role.GOALIE:
            continue
        ox, oy = points[own]
        kept = math.hypot(r.x_m - ox, r.y_m - oy) - bonus_m
        for role in others:
            if role is not own:
                x_m, y_m = points[role]
                if math.hypot(r.x_m - x_m, r.y_m - y_m) <= kept:
                    return False
    return True

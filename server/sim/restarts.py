"""The referee's restarts as the simulator performs them: kick-off (ball on the centre spot,
both teams on their spots) and free ball (ball to the nearest free-ball spot, robots near it
moved back towards their own goal)."""

from __future__ import annotations

import math

import numpy as np

from server.field import FieldSpec
from server.sim.opponents import CHASER_KICKOFF
from server.sim.physics import Physics

HOME_KICKOFF: tuple[tuple[float, float], ...] = (
    (-1.22, 0.0),
    (-0.90, 0.0),
    (-0.40, 0.35),
    (-0.40, -0.35),
    (-0.20, 0.0),
)
CLEAR_RADIUS_M = 0.2
"""A robot closer than this to a free-ball spot is moved away from it."""


def kickoff(
    physics: Physics,
    rng: np.random.Generator,
    jitter_m: float = 0.0,
    failed: frozenset[int] = frozenset(),
    keeper: int = 0,
) -> None:
    """Ball on the centre spot, both teams on their kick-off spots (each up to ``jitter_m`` off).
    The ``keeper`` (the robot the team names goalie, robot 0 unless reallocation named another)
    takes the goalie's spot and robot 0 the keeper's.

    A ``failed`` home robot cannot drive to its spot, so it stays where it died (a robot that
    stops obeying is not put back in place by the restart); only if it stands within
    CLEAR_RADIUS_M of the centre spot is it moved back as at a free ball, off the ball."""
    jitter = rng.uniform(-jitter_m, jitter_m, size=(len(HOME_KICKOFF) + 1, 2))
    bx, by = float(jitter[0, 0]), float(jitter[0, 1])
    physics.teleport_ball(bx, by)
    placed = 0
    spots = list(HOME_KICKOFF)
    spots[0], spots[keeper] = spots[keeper], spots[0]
    for i, (x, y) in enumerate(spots):
        if i in failed:
            pose = physics.home_pose(i)
            away = clear_of(pose.x_m, pose.y_m, bx, by, physics.config.field.home_goal_m, placed)
            if away is not None:
                placed += 1
                physics.teleport_home(i, away[0], away[1], pose.theta_rad)
            continue
        physics.teleport_home(i, x + float(jitter[i + 1, 0]), y + float(jitter[i + 1, 1]), 0.0)
    for i, (x, y) in enumerate(CHASER_KICKOFF[: len(physics.opponents)]):
        physics.teleport_opponent(i, x, y, math.pi)


def free_ball(physics: Physics, spot: tuple[float, float], field: FieldSpec) -> None:
    """Ball to ``spot``; robots within CLEAR_RADIUS_M of it are moved back towards their goal."""
    sx, sy = spot
    physics.teleport_ball(sx, sy)
    teams = (
        (len(physics.home), physics.home_pose, physics.teleport_home, field.home_goal_m),
        (
            len(physics.opponents),
            physics.opponent_pose,
            physics.teleport_opponent,
            field.opponent_goal_m,
        ),
    )
    for count, pose_of, teleport, goal in teams:
        placed = 0
        for index in range(count):
            pose = pose_of(index)
            away = clear_of(pose.x_m, pose.y_m, sx, sy, goal, placed)
            if away is not None:
                placed += 1
                teleport(index, away[0], away[1], pose.theta_rad)


def clear_of(
    x: float, y: float, sx: float, sy: float, goal: tuple[float, float], placed: int
) -> tuple[float, float] | None:
    """Where a robot within 0.2 m of a free-ball spot goes: 0.25 m from it towards its own
    goal, each further robot one robot-width (0.18 m) to the side, towards the field's centre.
    """
    if math.hypot(x - sx, y - sy) >= CLEAR_RADIUS_M:
        return None
    dx, dy = goal[0] - sx, goal[1] - sy
    norm = math.hypot(dx, dy) or 1.0
    ux, uy = dx / norm, dy / norm
    side = 0.18 * placed * (1.0 if sy < 0 else -1.0)
    # The side step runs along the spot's y towards the centre line; it never reaches a wall.
    return (sx + ux * 0.25, sy + uy * 0.25 + side)

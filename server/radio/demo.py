"""A demo plan stream for bringing up robot firmware: robots circling their formation spots.

Pure: the world and plan at time ``t_ns`` are a function of ``t_ns`` alone, so a firmware author
sees smoothly moving poses, goto targets just ahead of each robot, and one robot kicking.
"""

from __future__ import annotations

import math

from server.field import DEFAULT_FIELD
from server.world import Ball, Command, HomeRobot, Mode, Opponent, Plan, RobotPlan, Role, WorldState

_ROLES = (Role.GOALIE, Role.DEFENDER, Role.LEFT_WING, Role.RIGHT_WING, Role.CENTRE)
_HOME_SPOTS_M = ((-1.20, 0.0), (-0.70, 0.0), (-0.20, 0.45), (-0.20, -0.45), (0.10, 0.0))
_RADIUS_M = 0.12
_PERIOD_S = 8.0
_LEAD_RAD = 0.6  # how far ahead on its circle each robot's goto target sits


def demo_world_and_plan(
    t_ns: int, *, n_robots: int = 5, n_opponents: int = 5
) -> tuple[WorldState, Plan]:
    """The demo at ``t_ns``: robot ``n_robots - 1`` kicks towards the opponent goal."""
    if not 0 <= n_robots <= 255 or not 0 <= n_opponents <= 255:
        raise ValueError("robots and opponents must each be between 0 and 255")
    phase = 2.0 * math.pi * (t_ns / 1e9) / _PERIOD_S
    home, plans = [], []
    for i in range(n_robots):
        cx, cy = _spot(i)
        a = phase + i
        x, y = cx + _RADIUS_M * math.cos(a), cy + _RADIUS_M * math.sin(a)
        role = _ROLES[i] if i < len(_ROLES) else Role.CENTRE
        home.append(HomeRobot(i, x, y, _wrap(a + math.pi / 2.0), role))
        if i == n_robots - 1 and n_robots > 1:
            gx, gy = DEFAULT_FIELD.opponent_goal_m
            plans.append(RobotPlan(i, role, Command.KICK, gx, gy))
        else:
            tx = cx + _RADIUS_M * math.cos(a + _LEAD_RAD)
            ty = cy + _RADIUS_M * math.sin(a + _LEAD_RAD)
            plans.append(RobotPlan(i, role, Command.GOTO, tx, ty))
    opponents = tuple(
        Opponent(0.3 + 0.9 * (j % 3) / 2.0, -0.5 + 0.25 * j) for j in range(n_opponents)
    )
    ball = Ball(0.4 * math.cos(phase / 2.0), 0.3 * math.sin(phase / 2.0))
    world = WorldState(ball=ball, home=tuple(home), opponents=opponents, t_ns=t_ns)
    plan = Plan(
        mode=Mode.ATTACK, kicker=n_robots - 1 if n_robots > 1 else None, robots=tuple(plans)
    )
    return world, plan


def _spot(i: int) -> tuple[float, float]:
    if i < len(_HOME_SPOTS_M):
        return _HOME_SPOTS_M[i]
    # Extra robots (firmware test rigs with many boards) line up along the halfway line.
    return (0.0, -0.6 + 0.1 * ((i - len(_HOME_SPOTS_M)) % 13))


def _wrap(angle_rad: float) -> float:
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi

"""The rr98 ball approach (no kicker): a still ball in the open, against a wall or in a corner
is moved within a few seconds by driving through it, and no kicker fires."""

from __future__ import annotations

import math

import numpy as np
import pytest

from server.field import DEFAULT_FIELD
from server.sim.dig import DigConfig, along_wall
from server.sim.engine import Match
from server.sim.profile import RR98
from server.world import Command, Mode, Plan, RobotPlan, WorldState

GOAL = (1.37, 0.0)
PARKED = ((-1.2, 0.0), (-0.9, 0.5), (-0.9, -0.5), (-0.75, 0.0))
"""The four robots that are not kicking, parked at the home end out of the kicker's way."""


def _kick_plan(world: WorldState) -> Plan:
    robots = tuple(
        RobotPlan(r.id, r.role, Command.KICK, *GOAL)
        if r.id == 4
        else RobotPlan(r.id, r.role, Command.HALT, r.x_m, r.y_m)
        for r in world.home
    )
    return Plan(Mode.ATTACK, None, robots)


def _seconds_until_moved(ball: tuple[float, float], limit_s: float) -> float | None:
    """Robot 4 (at -0.20, 0) told to kick a still ball at ``ball`` to the goal: the running
    time when the ball has moved 10 cm, or None within ``limit_s``."""
    match = Match(RR98.match_config("none"), _kick_plan, np.random.default_rng(1))
    match.physics.teleport_ball(*ball)
    for index, (x, y) in enumerate(PARKED):
        match.physics.teleport_home(index, x, y, 0.0)
    while match.referee.clock_s < limit_s:
        match.step()
        x, y = match.physics.ball_xy()
        if match.events or math.hypot(x - ball[0], y - ball[1]) > 0.10:
            assert match.kicks == 0
            return match.referee.clock_s
    return None


@pytest.mark.parametrize(
    "ball",
    [(0.40, 0.30), (-0.45, -0.35), (0.50, 0.74), (-0.30, 0.74), (1.345, 0.50)],
    ids=["open", "open-behind-the-robot", "side-wall", "side-wall-own-half", "far-end-wall"],
)
def test_an_rr98_robot_moves_a_still_ball_within_a_few_seconds(ball: tuple[float, float]) -> None:
    moved_s = _seconds_until_moved(ball, 6.0)
    assert moved_s is not None, f"the ball at {ball} lay still for 6 s"


@pytest.mark.parametrize("corner", [(1.335, 0.725), (1.335, -0.725)], ids=["left", "right"])
def test_an_rr98_robot_gets_a_ball_out_of_a_far_corner(corner: tuple[float, float]) -> None:
    # Against the corner panel (3 cm legs): the free ball is called after 10 s still.
    assert _seconds_until_moved(corner, 9.0) is not None


def test_a_ball_against_a_wall_is_driven_along_it_never_back_towards_the_home_end() -> None:
    margin, back = 0.08, 0.126
    # Mid-wall: along the wall towards the target, the line a margin off the wall.
    line = along_wall(0.5, 0.74, *GOAL, DEFAULT_FIELD, 0.12, margin, back, -1.0)
    assert line == pytest.approx((0.5, DEFAULT_FIELD.half_width_m - margin, 1.0, 0.0))
    # Near the home end the way towards the target has its spot behind beyond the end wall,
    # and the line never runs back towards the home corner (its panel would turn the ball
    # across the robot's own goal mouth); near the far end it runs on into the corner panel.
    assert along_wall(-1.25, -0.74, *GOAL, DEFAULT_FIELD, 0.12, margin, back, -1.0) is None
    line = along_wall(1.25, -0.74, *GOAL, DEFAULT_FIELD, 0.12, margin, back, -1.0)
    assert line is not None and line[2] == 1.0
    # The far end wall: towards the goal mouth. The home end wall and the open: no line.
    line = along_wall(1.345, 0.45, *GOAL, DEFAULT_FIELD, 0.12, margin, back, -1.0)
    assert line is not None and line[3] == -1.0
    assert along_wall(-1.345, 0.45, *GOAL, DEFAULT_FIELD, 0.12, margin, back, -1.0) is None
    assert along_wall(0.2, 0.1, *GOAL, DEFAULT_FIELD, 0.12, margin, back, -1.0) is None


def test_a_dig_rejects_a_bad_quantity_by_name() -> None:
    with pytest.raises(ValueError, match="still_ns"):
        DigConfig(still_ns=0)

"""The referee's commands drive the team: HALT halts, STOP keeps clear of the ball, play plays."""

from __future__ import annotations

import math

import pytest

from server.league.referee import (
    STOP_CLEARANCE_M,
    Gate,
    changes,
    gate_for,
    referee_state,
    restrain,
)
from server.league.view import TeamColour
from server.league.wire import parse_referee
from server.world import Ball, Command, HomeRobot, Mode, Plan, RobotPlan, Role, WorldState
from tests.league import packets


@pytest.mark.parametrize(
    ("command", "colour", "gate"),
    [
        ("HALT", TeamColour.YELLOW, Gate.HALT),
        ("TIMEOUT_BLUE", TeamColour.YELLOW, Gate.HALT),
        ("STOP", TeamColour.BLUE, Gate.STOP),
        ("NORMAL_START", TeamColour.BLUE, Gate.PLAY),
        ("FORCE_START", TeamColour.YELLOW, Gate.PLAY),
        ("DIRECT_FREE_YELLOW", TeamColour.YELLOW, Gate.PLAY),
        ("DIRECT_FREE_YELLOW", TeamColour.BLUE, Gate.STOP),
        ("PREPARE_KICKOFF_BLUE", TeamColour.BLUE, Gate.STOP),
        ("PREPARE_PENALTY_YELLOW", TeamColour.BLUE, Gate.STOP),
        ("BALL_PLACEMENT_BLUE", TeamColour.BLUE, Gate.STOP),
    ],
)
def test_each_command_puts_the_team_under_its_gate(
    command: str, colour: TeamColour, gate: Gate
) -> None:
    assert gate_for(command, colour) is gate
    state = referee_state(parse_referee(packets.referee(command)), colour)
    assert state.gate is gate and state.command == command


def _world() -> WorldState:
    return WorldState(
        Ball(0.0, 0.0),
        (
            HomeRobot(0, -4.0, 0.0, 0.0, Role.GOALIE),
            HomeRobot(1, -0.3, 0.1, 0.0, Role.CENTRE),
            HomeRobot(2, -1.0, 1.0, 0.0, Role.DEFENDER),
        ),
    )


def _plan() -> Plan:
    return Plan(
        Mode.ATTACK,
        1,
        (
            RobotPlan(0, Role.GOALIE, Command.GOTO, -4.2, 0.0),
            RobotPlan(1, Role.CENTRE, Command.KICK, 4.5, 0.0),
            RobotPlan(2, Role.DEFENDER, Command.GOTO, 0.1, 0.1),
        ),
    )


def test_halt_stops_every_robot_where_it_stands() -> None:
    plan = restrain(_plan(), _world(), Gate.HALT)
    assert {r.command for r in plan.robots} == {Command.HALT}
    assert [(r.target_x_m, r.target_y_m) for r in plan.robots] == [
        (-4.0, 0.0),
        (-0.3, 0.1),
        (-1.0, 1.0),
    ]


def test_stop_keeps_every_target_clear_of_the_ball_and_nobody_kicks() -> None:
    plan = restrain(_plan(), _world(), Gate.STOP)
    assert Command.KICK not in {r.command for r in plan.robots} and plan.kicker is None
    for r in plan.robots:
        assert math.hypot(r.target_x_m, r.target_y_m) >= STOP_CLEARANCE_M - 1e-9
    assert plan.robots[0].target_x_m == -4.2  # already clear: untouched
    assert restrain(_plan(), _world(), Gate.PLAY) == _plan()


def test_every_change_is_an_event_and_repeats_are_not() -> None:
    colour = TeamColour.YELLOW
    first = referee_state(parse_referee(packets.referee("STOP", counter=1)), colour)
    same = referee_state(parse_referee(packets.referee("STOP", counter=1)), colour)
    halt = referee_state(parse_referee(packets.referee("HALT", counter=2)), colour)
    sided = referee_state(
        parse_referee(
            packets.referee("HALT", counter=2, blue_on_positive=True, events=["BOT_TIPPED_OVER"])
        ),
        colour,
    )
    assert changes(None, first) == [("referee", "STOP: stop (NORMAL_FIRST_HALF)")]
    assert changes(first, same) == []
    assert changes(same, halt) == [("referee", "HALT: halt (NORMAL_FIRST_HALF)")]
    assert changes(halt, sided) == [
        ("referee", "blue defends the positive half"),
        ("referee", "game event BOT_TIPPED_OVER"),
    ]


def test_our_goalkeeper_and_the_placement_point_are_in_our_frame() -> None:
    msg = parse_referee(packets.referee("BALL_PLACEMENT_BLUE", blue_goalie=5, yellow_goalie=2))
    msg.designated_position.x, msg.designated_position.y = 1000.0, -500.0
    msg.blue_team_on_positive_half = True
    state = referee_state(msg, TeamColour.BLUE)
    assert state.our_goalie == 5
    assert state.designated_m == pytest.approx((-1.0, 0.5))

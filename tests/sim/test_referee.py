"""Referee: a goal counts once and restarts play; a still ball is a free ball at 10 s, not 9."""

from __future__ import annotations

import numpy as np

from server.maps.control_arm import control_arm_plan
from server.sim.engine import Match, MatchConfig
from server.sim.referee import Event, Referee
from server.world import Mode, Plan, WorldState

DT_S = 0.01


def _halt_everyone(world: WorldState) -> Plan:
    return Plan(Mode.DEFEND, None, ())  # no entries: every robot halts where it stands


def test_a_scripted_goal_is_counted_once_and_play_restarts_from_the_centre() -> None:
    match = Match(MatchConfig(opponents="none"), _halt_everyone, np.random.default_rng(0))
    match.run_until(0.2)
    match.physics.teleport_ball(1.2, 0.05, 1.5, 0.0)
    match.run_until(3.0)
    assert match.metrics.goals_for == 1
    assert match.metrics.goals_against == 0
    bx, by, _, _ = match.physics.ball_state()
    assert abs(bx) < 0.05 and abs(by) < 0.05  # kick-off spot


def test_ball_into_our_own_goal_counts_against() -> None:
    match = Match(MatchConfig(opponents="none"), _halt_everyone, np.random.default_rng(0))
    match.run_until(0.2)
    match.physics.teleport_ball(-1.1, -0.18, -1.5, 0.0)  # past the goalie's side
    match.run_until(3.0)
    assert (match.metrics.goals_for, match.metrics.goals_against) == (0, 1)


def test_a_ball_resting_on_the_goal_line_is_not_a_goal() -> None:
    referee = Referee()
    half = referee.config.field.half_length_m
    for _ in range(50):
        assert referee.observe(half + 0.01, 0.0, DT_S) is None  # partly over the line


def test_a_still_ball_becomes_a_free_ball_at_10_s_not_9() -> None:
    referee = Referee()
    events = [referee.observe(0.3, 0.2, DT_S) for _ in range(1100)]
    first = next(i for i, e in enumerate(events) if e is not None)
    assert events[first] is Event.FREE_BALL
    # The first sample only anchors the resting point, so 10 s of running clock ends at 1001.
    assert 999 <= first <= 1001
    assert all(e is None for e in events[:900])


def test_a_ball_that_moves_more_than_5_cm_restarts_the_free_ball_count() -> None:
    referee = Referee()
    for _ in range(900):
        assert referee.observe(0.3, 0.2, DT_S) is None
    assert referee.observe(0.36, 0.2, DT_S) is None  # moved 6 cm: a new resting point
    for _ in range(900):
        assert referee.observe(0.36, 0.2, DT_S) is None


def test_free_ball_restart_in_a_match_at_10_s_with_the_clock_stopped_for_it() -> None:
    match = Match(MatchConfig(opponents="none"), _halt_everyone, np.random.default_rng(0))
    match.physics.teleport_ball(0.3, 0.2)
    match.run_until(9.0)
    assert match.metrics.free_balls == 0
    match.run_until(10.5)
    assert match.metrics.free_balls == 1
    spot = match.referee.free_ball_spot(0.3, 0.2)
    bx, by, _, _ = match.physics.ball_state()
    assert abs(bx - spot[0]) < 0.01 and abs(by - spot[1]) < 0.01


def test_control_arm_tells_every_robot_to_kick_to_the_goal_mouth() -> None:
    match = Match(MatchConfig(), control_arm_plan, np.random.default_rng(0))
    plan = control_arm_plan(match.truth())
    goal = match.field.opponent_goal_m
    assert {r.command.value for r in plan.robots} == {"kick"}
    assert all((r.target_x_m, r.target_y_m) == goal for r in plan.robots)
    assert len(plan.robots) == 5

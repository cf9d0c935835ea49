"""Failures in headless sessions (``match --fail``): the robot stops, and with reallocation its
task passes to another robot; without it, MAPS cannot reallocate (paper 4.1)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from server.sim.failures import Failure, parse_failures, run_with_failures
from server.sim.session import SessionConfig, build_match, run_session
from server.world import RobotHealth, Role


def test_a_failed_defenders_task_is_covered_only_with_reallocation() -> None:
    failure = (Failure("defender", 5.0),)
    on = run_session(SessionConfig(opponents="chaser", minutes=0.5, failures=failure,
                                   reallocation=True))  # fmt: skip
    off = run_session(SessionConfig(opponents="chaser", minutes=0.5, failures=failure,
                                    reallocation=False))  # fmt: skip
    assert on["failures"] == off["failures"] == 1
    assert on["covered"] == [True] and on["cover_s"][0] < 10.0
    assert off["covered"] == [False] and off["cover_s"][0] == pytest.approx(25.0, abs=0.1)


def test_the_failed_robot_stops_obeying() -> None:
    config = SessionConfig(opponents="stationary", minutes=0.3, failures=(Failure("centre", 2.0),))
    match = build_match(config)
    run_with_failures(match, config.failures, 2.5)
    assert 4 in match.failed
    # The centre dies on its kick-off spot behind the ball, where the next kicker must come and
    # pushes it: it may be shoved (contact), but it never drives. Its own motion is what it
    # moved in steps in which it touched nothing, while the plan kept sending it elsewhere.
    physics = match.physics
    own_m, told_away = 0.0, False
    while match.referee.clock_s < 6.0:
        before, free = physics.home_pose(4), physics.contacts.touching[4] == 0
        match.step()
        after = physics.home_pose(4)
        if free and physics.contacts.touching[4] == 0:
            own_m += math.dist((before.x_m, before.y_m), (after.x_m, after.y_m))
        plan = match.last_plan
        assert plan is not None
        told = plan.for_robot(4)
        told_away |= math.dist((after.x_m, after.y_m), (told.target_x_m, told.target_y_m)) > 0.2
    assert told_away
    assert own_m < 0.01  # a driven robot covers 0.01 m in a few steps


def test_fail_specs_parse_and_bad_ones_name_the_problem() -> None:
    assert parse_failures("defender@30, kicker@45.5") == (
        Failure("defender", 30.0),
        Failure("kicker", 45.5),
    )
    for text, message in (("striker@3", "unknown robot"), ("defender", "ROLE@SECONDS"),
                          ("defender@soon", "not a number")):  # fmt: skip
        with pytest.raises(ValueError, match=message):
            parse_failures(text)
    done = subprocess.run(
        [sys.executable, "-m", "server", "match", "--fail", "defender@x", "--minutes", "0.1"],
        capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1
    assert "not a number" in done.stderr


def test_match_cli_reports_the_failures() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "server", "match", "--opponents", "chaser", "--minutes", "0.3",
         "--fail", "goalie@3", "--reallocation", "on", "--json"],
        capture_output=True, text=True, timeout=240, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    session = out["sessions"][0]
    assert session["failures"] == 1 and len(session["cover_s"]) == 1
    assert out["config"]["failures"] == ["goalie@3"]
    assert out["config"]["params_changed"] == {}


def test_the_goalies_replacement_reaches_the_goalies_post() -> None:
    # The goalie dies out of its goal; reallocation names another robot goalie, and the referee
    # lets the new keeper into the goal area (one keeper at a time), so it stands on the
    # goalie's line, not at the area's front edge where a field robot's firmware stops it.
    config = SessionConfig(opponents="stationary", minutes=0.5, reallocation=True)
    match = build_match(config)
    run_with_failures(match, (), 6.0)  # after the opening goals' kick-offs
    match.failed.add(0)
    match.physics.teleport_home(0, -1.0, 0.55, 0.0)  # free, and away from the goalie's post
    # Goals come about once a second against the blocks, and each kick-off puts the new keeper
    # back on its starting spot (by robot, not by role), so it is judged at every frame: at
    # some frame it stands at its target, well inside the goal area.
    area_front_x_m = -match.field.half_length_m + 0.25
    at_post = False
    while match.referee.clock_s < 14.0 and not at_post:
        run_with_failures(match, (), match.referee.clock_s + 0.04)
        plan = match.last_plan
        assert plan is not None
        keeper = next((r for r in plan.robots if r.role is Role.GOALIE and r.id != 0), None)
        if keeper is None or plan.for_robot(0).health is not RobotHealth.FAILED:
            continue
        assert match.keeper == keeper.id
        assert match.firmware[keeper.id].config.may_enter_goal_area
        assert not match.firmware[0].config.may_enter_goal_area
        pose = match.physics.home_pose(keeper.id)
        at_post = (
            pose.x_m < area_front_x_m - 0.1  # well inside the area, where a field robot stops
            and math.dist((pose.x_m, pose.y_m), (keeper.target_x_m, keeper.target_y_m)) < 0.05
        )
    assert at_post

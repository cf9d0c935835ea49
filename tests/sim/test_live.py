"""The live simulator's hooks: speed, pause, teleport, failure injection, reset, radio bytes."""

from __future__ import annotations

import math

import pytest

from server.radio.frame import RadioFrame, RobotEntry, encode
from server.sim.engine import MatchConfig
from server.sim.live import Simulator
from server.world import Command


def test_advance_follows_the_clock_at_speed_and_stops_when_paused() -> None:
    sim = Simulator(MatchConfig(opponents="none"))
    sim.speed = 4.0
    assert sim.advance(0.05) == 20  # 0.2 s of simulation at 10 ms a step
    sim.pause()
    assert sim.advance(0.05) == 0
    sim.step(3)  # single steps still work while paused
    assert sim.match.step_index == 23
    with pytest.raises(ValueError, match="speed"):
        sim.speed = math.nan


def test_teleport_and_a_failed_robot_stops_obeying() -> None:
    sim = Simulator(MatchConfig(opponents="none"))
    sim.teleport_ball(0.5, -0.3)
    bx, by, _, _ = sim.match.physics.ball_state()
    assert (round(bx, 6), round(by, 6)) == (0.5, -0.3)
    sim.teleport_robot(2, -0.5, 0.5, 0.0)
    sim.inject_failure(2)
    others_speed = 0.0
    last = sim.match.physics.home_pose(2)
    for _ in range(300):  # the control arm tells every robot to kick: robot 2 must not move
        events = len(sim.match.events)
        sim.step()
        pose = sim.match.physics.home_pose(2)
        if len(sim.match.events) == events:  # (a restart puts it on its kick-off spot)
            assert math.hypot(pose.x_m - last.x_m, pose.y_m - last.y_m) < 0.002
        last = pose
        moving = sim.match.physics.home_pose(4)
        others_speed = max(others_speed, math.hypot(moving.vx_mps, moving.vy_mps))
    assert others_speed > 0.3  # while the others do play
    with pytest.raises(ValueError, match="not inside the field"):
        sim.teleport_ball(3.0, 0.0)
    with pytest.raises(ValueError, match="no robot 9"):
        sim.inject_failure(9)


def test_reset_with_the_same_seed_replays_the_same_match() -> None:
    sim = Simulator(MatchConfig(), seed=4)
    sim.step(400)
    first = sim.truth()
    sim.reset(seed=4)
    sim.step(400)
    assert sim.truth() == first


def test_external_radio_bytes_drive_the_robots() -> None:
    sim = Simulator(MatchConfig(opponents="none"), external_radio=True)
    start = sim.match.physics.home_pose(1)
    for seq in range(1, 60):
        pose = sim.match.physics.home_pose(1)
        entry = RobotEntry(
            1,
            Command.GOTO,
            round(pose.x_m * 1000),
            round(pose.y_m * 1000),
            round(pose.theta_rad * 1000),
            -400,
            300,
        )
        sim.radio_write(encode(RadioFrame(seq, seq * 40, False, None, (entry,), ())))
        sim.step(4)
    end = sim.match.physics.home_pose(1)
    assert math.hypot(end.x_m + 0.4, end.y_m - 0.3) < math.hypot(start.x_m + 0.4, start.y_m - 0.3)

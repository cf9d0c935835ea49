"""Firmware: reaches goto targets, kicks towards a target, halts on the watchdog and HALT_ALL.

Frames go through the real radio codec (the simulator's Match), as on the real field.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

import numpy as np

from server.radio.frame import RadioFrame, RobotEntry
from server.sim.engine import Match, MatchConfig
from server.sim.firmware import Firmware
from server.world import Command, Mode, Plan, RobotPlan, WorldState


def _one_robot_plan(
    robot_id: int, command: Command, target: tuple[float, float]
) -> Callable[[WorldState], Plan]:
    """Robot ``robot_id`` gets the command; every other robot halts where it stands."""

    def plan(world: WorldState) -> Plan:
        robots = []
        for r in world.home:
            if r.id == robot_id:
                robots.append(RobotPlan(r.id, r.role, command, *target))
            else:
                robots.append(RobotPlan(r.id, r.role, Command.HALT, r.x_m, r.y_m))
        return Plan(Mode.ATTACK, robot_id, tuple(robots))

    return plan


def test_goto_reaches_targets_in_an_empty_field() -> None:
    for target in ((0.8, 0.5), (-0.3, -0.55), (0.4, -0.2)):
        match = Match(
            MatchConfig(opponents="none"),
            _one_robot_plan(4, Command.GOTO, target),
            np.random.default_rng(0),
        )
        match.physics.teleport_ball(1.2, 0.7)  # out of the way
        for _ in range(500):  # 5 s
            match.step()
        pose = match.physics.home_pose(4)
        assert math.hypot(pose.x_m - target[0], pose.y_m - target[1]) < 0.05, target
        assert abs(pose.vx_mps) + abs(pose.vy_mps) < 0.05  # and stopped there


def test_kick_sends_a_stationary_ball_towards_the_target() -> None:
    ball = (0.2, 0.1)
    for target in ((1.2, 0.5), (1.0, -0.4), (0.2, 0.7)):
        match = Match(
            MatchConfig(opponents="none"),
            _one_robot_plan(4, Command.KICK, target),
            np.random.default_rng(0),
        )
        match.physics.teleport_ball(*ball)
        heading = None
        for _ in range(600):
            match.step()
            bx, by, vx, vy = match.physics.ball_state()
            if math.hypot(vx, vy) > 0.8:
                heading = math.atan2(vy, vx)
                break
        assert heading is not None, f"never kicked towards {target}"
        assert math.hypot(bx - ball[0], by - ball[1]) < 0.1  # not dribbled far first
        # From where it was kicked: a nudge while getting behind it is allowed.
        wanted = math.atan2(target[1] - by, target[0] - bx)
        error = abs((heading - wanted + math.pi) % (2 * math.pi) - math.pi)
        assert error < math.radians(15), (target, math.degrees(error))


def _frame(seq: int, *, halt_all: bool = False) -> RadioFrame:
    entry = RobotEntry(3, Command.GOTO, 0, 0, 0, 800, 0)
    return RadioFrame(seq, seq * 40, halt_all, (500, 500), (entry,), ())


def test_watchdog_halts_after_300_ms_without_a_valid_frame() -> None:
    fw = Firmware(3)
    assert fw.watchdog_expired(0)  # nothing received yet
    fw.receive(_frame(1), now_ns=0)
    for t_ms in range(20, 300, 20):
        wheels = fw.update(t_ms * 1_000_000)
    assert fw.active_command is Command.GOTO
    assert wheels.left_mps > 0 and wheels.right_mps > 0
    assert not fw.watchdog_expired(299_000_000)
    assert fw.watchdog_expired(301_000_000)
    speeds = []
    for t_ms in range(310, 800, 20):
        wheels = fw.update(t_ms * 1_000_000)
        speeds.append(wheels.left_mps + wheels.right_mps)
    assert fw.active_command is Command.HALT
    assert speeds[-1] == 0.0
    # Smoothly: the speed ramps down over several updates, not at once.
    assert speeds[0] > 0.0
    assert all(b <= a for a, b in itertools.pairwise(speeds))


def test_halt_all_stops_every_command_and_a_frame_without_us_does_not_feed_the_watchdog() -> None:
    fw = Firmware(3)
    fw.receive(_frame(1), now_ns=0)
    fw.receive(_frame(2, halt_all=True), now_ns=40_000_000)
    fw.update(50_000_000)
    assert fw.active_command is Command.HALT
    other = RadioFrame(3, 120, False, None, (RobotEntry(1, Command.GOTO, 0, 0, 0, 1, 1),), ())
    fw.receive(_frame(3), now_ns=80_000_000)
    for k in range(10):
        fw.receive(other, now_ns=100_000_000 + k * 40_000_000)
    assert fw.watchdog_expired(400_000_000)

"""Commands to a league simulator: velocities towards the targets in the simulator's frame, the
kicker armed only when lined up, zero for HALT; sent as real datagrams."""

from __future__ import annotations

import math
import time

import pytest

from server.league.net import Endpoint, SimRobotLink, UdpReceiver
from server.league.proto.ssl_simulation_control_pb2 import SimulatorCommand
from server.league.proto.ssl_simulation_robot_control_pb2 import RobotControl
from server.league.simcmd import BEHIND_BALL_M, MAX_SPEED_MPS, robot_control
from server.league.view import LeagueView, TeamColour
from server.world import Ball, Command, HomeRobot, Mode, Plan, RobotPlan, Role, WorldState


def _decode(data: bytes) -> dict[int, tuple[float, float, float, float]]:
    control = RobotControl()
    control.ParseFromString(data)
    out = {}
    for c in control.robot_commands:
        v = c.move_command.global_velocity
        out[c.id] = (v.vel_x, v.vel_y, v.vel_angular, c.kick_speed)
    return out


def _world() -> WorldState:
    return WorldState(
        Ball(1.0, 0.0),
        (
            HomeRobot(1, 0.0, 0.0, 0.0, Role.CENTRE),
            HomeRobot(2, 1.0 - BEHIND_BALL_M, 0.0, 0.0, Role.LEFT_WING),
            HomeRobot(3, -2.0, 1.0, 0.0, Role.DEFENDER),
        ),
    )


def _plan() -> Plan:
    return Plan(
        Mode.ATTACK,
        2,
        (
            RobotPlan(1, Role.CENTRE, Command.GOTO, 0.0, 2.0),
            RobotPlan(2, Role.LEFT_WING, Command.KICK, 4.5, 0.0),
            RobotPlan(3, Role.DEFENDER, Command.HALT, -2.0, 1.0),
            RobotPlan(9, Role.RIGHT_WING, Command.GOTO, 0.0, 0.0),  # unseen: not commanded
        ),
    )


@pytest.mark.parametrize("flip", [False, True])
def test_velocities_point_to_the_targets_in_the_simulators_frame(flip: bool) -> None:
    sign = -1.0 if flip else 1.0
    cmds = _decode(robot_control(_plan(), _world(), LeagueView(TeamColour.BLUE, flip)))
    assert sorted(cmds) == [1, 2, 3]
    vx, vy, _, kick = cmds[1]
    assert (vx, sign * vy) == pytest.approx((0.0, MAX_SPEED_MPS), abs=1e-6) and kick == 0.0
    vx, vy, _, kick = cmds[2]  # lined up behind the ball towards +x: through it, kicker armed
    assert sign * vx > 0 and kick > 0
    assert cmds[3] == (0.0, 0.0, 0.0, 0.0)


def test_a_kicker_not_yet_behind_the_ball_goes_there_first() -> None:
    world = WorldState(Ball(1.0, 0.0), (HomeRobot(2, 1.5, 0.0, math.pi, Role.CENTRE),))
    plan = Plan(Mode.ATTACK, 2, (RobotPlan(2, Role.CENTRE, Command.KICK, 4.5, 0.0),))
    vx, _, omega, kick = _decode(robot_control(plan, world, LeagueView()))[2]
    assert vx < 0 and kick == 0.0 and omega != 0.0


def test_the_link_sends_datagrams_and_halt_stops_everyone() -> None:
    receiver = UdpReceiver(Endpoint("127.0.0.1", 0))
    control = UdpReceiver(Endpoint("127.0.0.1", 0))
    port = receiver.port
    link = SimRobotLink(
        Endpoint("127.0.0.1", port),
        LeagueView(TeamColour.BLUE, flip=True),
        Endpoint("127.0.0.1", control.port),
    )
    try:
        link.send(_plan(), _world())
        link.halt()
        deadline = time.monotonic() + 2.0
        got: list[bytes] = []
        while len(got) < 2 and time.monotonic() < deadline:
            got += [data for _, data in receiver.read()]
            time.sleep(0.01)
        assert len(got) == 2
        assert sorted(_decode(got[0])) == [1, 2, 3]
        halted = _decode(got[1])
        assert sorted(halted) == [1, 2, 3, 9]
        assert all(v == (0.0, 0.0, 0.0, 0.0) for v in halted.values())
        stats = link.stats()
        assert stats.frames_sent == 2 and stats.halt_frames_sent == 1
        assert link.place([(3, -1.0, 0.5, 0.0)], (0.2, 0.0))
        placed: list[bytes] = []
        while not placed and time.monotonic() < deadline + 2.0:
            placed += [data for _, data in control.read()]
            time.sleep(0.01)
        command = SimulatorCommand()
        command.ParseFromString(placed[0])
        robot = command.control.teleport_robot[0]
        assert (robot.id.id, robot.id.team) == (3, 2)  # BLUE
        assert (robot.x, robot.y) == pytest.approx((1.0, -0.5))  # our frame turned
        assert abs(abs(robot.orientation) - math.pi) < 1e-6
        assert command.control.teleport_ball.x == pytest.approx(-0.2)
    finally:
        link.close()
        receiver.close()
        control.close()

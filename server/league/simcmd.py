"""The plan as league robot commands, for a simulator (grSim, the ER-Force simulator) that takes
the league's robot control protocol (``--radio sslsim:HOST:PORT``).

The simulators take velocities, not targets, so this is the robots' firmware on the host side: a
proportional drive to each target, speed-limited, turning to face where the robot is going; for a
kick, to the point behind the ball on the line to the kick target, then through the ball with the
kicker armed. Velocities are global (the simulator's field frame, metres per second), so our
frame is turned back into the league's with the team's view.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from server.league.proto.ssl_gc_common_pb2 import BLUE, YELLOW
from server.league.proto.ssl_simulation_control_pb2 import SimulatorCommand
from server.league.proto.ssl_simulation_robot_control_pb2 import RobotControl
from server.league.view import LeagueView, TeamColour, wrap_rad
from server.world import Command, HomeRobot, Plan, RobotPlan, WorldState

MAX_SPEED_MPS = 2.0
SPEED_GAIN_PER_S = 3.0
MAX_TURN_RAD_PER_S = 6.0
TURN_GAIN_PER_S = 4.0
KICK_SPEED_MPS = 5.0
BEHIND_BALL_M = 0.12
"""Where a kicker lines up: this far behind the ball's centre (robot radius + ball radius)."""
KICK_READY_M = 0.05
KICK_READY_RAD = 0.2


def _drive(robot: HomeRobot, tx: float, ty: float, heading: float) -> tuple[float, float, float]:
    dx, dy = tx - robot.x_m, ty - robot.y_m
    vx, vy = SPEED_GAIN_PER_S * dx, SPEED_GAIN_PER_S * dy
    speed = math.hypot(vx, vy)
    if speed > MAX_SPEED_MPS:
        vx, vy = vx * MAX_SPEED_MPS / speed, vy * MAX_SPEED_MPS / speed
    turn = TURN_GAIN_PER_S * wrap_rad(heading - robot.theta_rad)
    return vx, vy, max(-MAX_TURN_RAD_PER_S, min(MAX_TURN_RAD_PER_S, turn))


def robot_velocity(r: RobotPlan, robot: HomeRobot, world: WorldState) -> tuple[float, ...]:
    """(vx, vy, omega, kick_speed) in our frame for one robot's command."""
    if r.command is Command.HALT:
        return 0.0, 0.0, 0.0, 0.0
    if r.command is Command.KICK and world.ball is not None:
        bx, by = world.ball.x_m, world.ball.y_m
        aim = math.atan2(r.target_y_m - by, r.target_x_m - bx)
        px, py = bx - BEHIND_BALL_M * math.cos(aim), by - BEHIND_BALL_M * math.sin(aim)
        lined_up = (
            math.hypot(robot.x_m - px, robot.y_m - py) <= KICK_READY_M
            and abs(wrap_rad(aim - robot.theta_rad)) <= KICK_READY_RAD
        )
        if lined_up:  # drive through the ball with the kicker armed
            vx, vy, omega = _drive(robot, bx, by, aim)
            return vx, vy, omega, KICK_SPEED_MPS
        vx, vy, omega = _drive(robot, px, py, aim)
        return vx, vy, omega, 0.0
    heading = robot.theta_rad
    if math.hypot(r.target_x_m - robot.x_m, r.target_y_m - robot.y_m) > 0.05:
        heading = math.atan2(r.target_y_m - robot.y_m, r.target_x_m - robot.x_m)
    vx, vy, omega = _drive(robot, r.target_x_m, r.target_y_m, heading)
    return vx, vy, omega, 0.0


def robot_control(plan: Plan, world: WorldState, view: LeagueView) -> bytes:
    """One RobotControl datagram for every planned robot that vision sees."""
    control = RobotControl()
    for r in plan.robots:
        robot = world.robot(r.id)
        if robot is None:
            continue
        vx, vy, omega, kick = robot_velocity(r, robot, world)
        command = control.robot_commands.add()
        command.id = r.id
        move = command.move_command.global_velocity
        move.vel_x, move.vel_y = view.to_league(vx, vy)
        move.vel_angular = omega  # half a turn of the frame keeps counter-clockwise
        command.kick_speed = kick
    return control.SerializeToString()


def stop_all(ids: Iterable[int]) -> bytes:
    """Every robot still: zero velocity, kicker off."""
    control = RobotControl()
    for robot_id in sorted(set(ids)):
        command = control.robot_commands.add()
        command.id = robot_id
        move = command.move_command.global_velocity
        move.vel_x = move.vel_y = move.vel_angular = 0.0
        command.kick_speed = 0.0
    return control.SerializeToString()


def teleport(
    view: LeagueView,
    robots: Iterable[tuple[int, float, float, float]],
    ball: tuple[float, float] | None = None,
) -> bytes:
    """A SimulatorCommand (the simulation control protocol) placing our robots, (id, x_m, y_m,
    theta_rad) in our frame, and the ball, at rest: a match reset in the simulator."""
    command = SimulatorCommand()
    control = command.control
    team = YELLOW if view.colour is TeamColour.YELLOW else BLUE
    if ball is not None:
        b = control.teleport_ball
        b.x, b.y = view.to_league(*ball)
        b.z = b.vx = b.vy = b.vz = 0.0
        b.teleport_safely = True
    for robot_id, x_m, y_m, theta_rad in robots:
        r = control.teleport_robot.add()
        r.id.id, r.id.team = robot_id, team
        r.x, r.y = view.to_league(x_m, y_m)
        r.orientation = view.angle_to_league(theta_rad)
        r.v_x = r.v_y = r.v_angular = 0.0
    return command.SerializeToString()

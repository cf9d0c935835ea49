"""The goalie's own behaviour: it is excluded from MAPS (paper §3.3, "its job is specialised").

It stands ``goalie_depth_m`` in front of its goal line and slides along the goal mouth to stay
between the ball and the goal: at the ball's y, or, when the ball rolls towards the goal, where
the ball will cross the goalie's line. When the ball is inside its goal area it clears: a kick
up-field towards the touch line on the ball's side, away from the goal mouth. With the ball
unseen it holds the centre of the goal mouth.
"""

from __future__ import annotations

import math

from server.field import FieldSpec
from server.maps.params import Params
from server.world import Ball, Command, HomeRobot, RobotPlan

ROBOT_HALF_WIDTH_M = 0.075
APPROACHING_SPEED_MPS = 0.1
"""Below this speed towards goal the ball is treated as standing still."""


def in_goal_area(spec: FieldSpec, x_m: float, y_m: float, params: Params) -> bool:
    return (
        x_m < -spec.half_length_m + params.goal_area_depth_m
        and abs(y_m) < params.goal_area_half_width_m
    )


def goalie_plan(spec: FieldSpec, goalie: HomeRobot, ball: Ball | None, params: Params) -> RobotPlan:
    line_x_m = -spec.half_length_m + params.goalie_depth_m
    reach_m = max(spec.goal_width_m / 2.0 - ROBOT_HALF_WIDTH_M, 0.0)
    if ball is None:
        return RobotPlan(goalie.id, goalie.role, Command.GOTO, line_x_m, 0.0)
    if in_goal_area(spec, ball.x_m, ball.y_m, params):
        side = math.copysign(1.0, ball.y_m) if ball.y_m != 0 else 1.0
        return RobotPlan(goalie.id, goalie.role, Command.KICK, 0.0, side * spec.half_width_m * 0.6)
    guard_y_m = ball.y_m
    if ball.vx_mps < -APPROACHING_SPEED_MPS and ball.x_m > line_x_m:
        time_s = (line_x_m - ball.x_m) / ball.vx_mps
        guard_y_m = ball.y_m + ball.vy_mps * time_s
    guard_y_m = min(max(guard_y_m, -reach_m), reach_m)
    return RobotPlan(goalie.id, goalie.role, Command.GOTO, line_x_m, guard_y_m)

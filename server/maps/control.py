"""Algorithm 1's two decisions: who kicks (the action selection field) and whether we are in
control of the ball (the paper leaves this open; our rule, with hysteresis, is below).

Ball control: d_us is the distance from the ball to the nearest home field robot, d_them to the
nearest opponent (infinite with none). From defence we take control when d_us < d_them - gain
margin; from attack we lose it when d_us > d_them + lose margin; in between the mode holds. So
a ball contested at equal distance does not make the team flicker between attack and defence.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from server.maps.params import Params
from server.world import HomeRobot, Mode, Opponent

Point = tuple[float, float]


def ball_distance_m(ball: Point, x_m: float, y_m: float) -> float:
    """The action selection field's value at a point: its distance from the ball, exactly (the
    grid samples the same function at cell centres)."""
    dx = x_m - ball[0]
    dy = y_m - ball[1]
    return math.sqrt(dx * dx + dy * dy)


def select_kicker(
    ball: Point,
    field_robots: Sequence[HomeRobot],
    previous: int | None,
    params: Params,
    penalties: Mapping[int, float] | None = None,
) -> int | None:
    """The field robot with the lowest action selection value; the previous kicker keeps the
    job unless another is ``kicker_hysteresis_m`` nearer. Ties go to the lower id. A robot the
    health monitor doubts has its ``penalties`` (metres) added, so the next robot takes the
    ball (docs/planner.md, "Health and reallocation")."""
    best: tuple[float, int] | None = None
    for robot in field_robots:
        value = ball_distance_m(ball, robot.x_m, robot.y_m)
        if penalties:
            value = value + penalties.get(robot.id, 0.0)
        if robot.id == previous:
            value -= params.kicker_hysteresis_m
        if best is None or (value, robot.id) < best:
            best = (value, robot.id)
    return None if best is None else best[1]


def ball_control(
    ball: Point,
    field_robots: Sequence[HomeRobot],
    opponents: Sequence[Opponent],
    previous: Mode | None,
    params: Params,
) -> Mode:
    """Attack when we are in control of the ball, defend otherwise (with hysteresis)."""
    if not field_robots:
        return Mode.DEFEND
    d_us = math.inf
    for robot in field_robots:
        d_us = min(d_us, ball_distance_m(ball, robot.x_m, robot.y_m))
    d_them = math.inf
    for opp in opponents:
        d_them = min(d_them, ball_distance_m(ball, opp.x_m, opp.y_m))
    if previous is Mode.ATTACK:
        return Mode.DEFEND if d_us > d_them + params.control_lose_margin_m else Mode.ATTACK
    if previous is Mode.DEFEND:
        return Mode.ATTACK if d_us < d_them - params.control_gain_margin_m else Mode.DEFEND
    return Mode.ATTACK if d_us <= d_them else Mode.DEFEND


def decide(
    ball: Point,
    field_robots: Sequence[HomeRobot],
    opponents: Sequence[Opponent],
    previous_mode: Mode | None,
    previous_kicker: int | None,
    params: Params,
    penalties: Mapping[int, float] | None = None,
) -> tuple[int | None, Mode]:
    """The kicker and the mode for this frame (``select_kicker`` and ``ball_control`` at once)."""
    return (
        select_kicker(ball, field_robots, previous_kicker, params, penalties),
        ball_control(ball, field_robots, opponents, previous_mode, params),
    )

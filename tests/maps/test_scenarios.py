"""The behaviours the paper reports (§3.5, §4.1), pinned as scenarios on the planner."""

from __future__ import annotations

import math

import numpy as np
import pytest

from server.maps.planner import FORMATION, Planner, plan_step
from server.world import Command, HomeRobot, Mode, Role
from tests.maps.worlds import team, world

ROBOT_RADIUS_M = 0.075


def _segment_distance(p, a, b) -> float:
    ax, ay = a
    bx, by = b
    px, py = p
    vx, vy = bx - ax, by - ay
    length2 = vx * vx + vy * vy
    t = 0.0 if length2 == 0 else min(max(((px - ax) * vx + (py - ay) * vy) / length2, 0.0), 1.0)
    return math.hypot(ax + t * vx - px, ay + t * vy - py)


def _target(plan, robot_id):
    robot = plan.for_robot(robot_id)
    assert robot is not None
    return (robot.target_x_m, robot.target_y_m)


@pytest.mark.parametrize("use_fast", [True, False])
def test_the_kicker_is_the_field_robot_nearest_the_ball_never_the_goalie(use_fast):
    home = team((-0.5, 0.2), (0.3, 0.5), (0.2, -0.5), (0.6, 0.0), goalie=(-1.2, 0.0))
    plan = plan_step(world((0.25, -0.35), home), use_fast=use_fast).plan
    assert plan.kicker == 3
    assert plan.for_robot(3).command is Command.KICK
    assert all(r.command is Command.GOTO for r in plan.robots if r.id != 3)
    # Just outside the goal area, at the goalie's side, a field robot kicks.
    plan = plan_step(world((-1.05, 0.05), home), use_fast=use_fast).plan
    assert plan.kicker == 1 and plan.for_robot(0).command is Command.GOTO


def test_in_an_open_field_the_kick_goes_towards_the_opponent_goal():
    for ball in [(0.0, 0.0), (-0.6, 0.4), (0.5, -0.5), (-1.0, -0.6)]:
        home = team((ball[0] - 0.12, ball[1]), (-0.6, 0.5), (-0.6, -0.5))
        plan = plan_step(world(ball, home)).plan
        target = _target(plan, plan.kicker)
        assert target[0] > ball[0] + 0.3, (ball, target)
        heading = math.atan2(target[1] - ball[1], target[0] - ball[0])
        assert abs(heading) < math.radians(50), (ball, target)


def test_the_kick_line_never_passes_through_an_opponent():
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(60):
        ball = (float(rng.uniform(-1.0, 0.6)), float(rng.uniform(-0.5, 0.5)))
        # Opponents in front of the ball, several of them on the line to the goal.
        opponents = [
            (ball[0] + float(rng.uniform(0.2, 0.8)), ball[1] + float(rng.uniform(-0.3, 0.3)))
        ]
        opponents += [
            (float(rng.uniform(-1.2, 1.2)), float(rng.uniform(-0.65, 0.65))) for _ in range(4)
        ]
        opponents = [(min(x, 1.3), y) for x, y in opponents]
        home = team((ball[0] - 0.12, ball[1]), (-0.8, 0.4), (-0.8, -0.4), (-0.3, 0.0))
        plan = plan_step(world(ball, home, tuple(opponents))).plan
        target = _target(plan, plan.kicker)
        for opp in opponents:
            if math.dist(opp, ball) > ROBOT_RADIUS_M + 0.05:  # not touching the ball
                assert _segment_distance(opp, ball, target) > ROBOT_RADIUS_M, (ball, opp, target)
        checked += 1
    assert checked == 60


def _attack_world():
    home = team((-0.7, 0.0), (0.1, 0.45), (0.1, -0.45), (0.05, 0.0))
    return world((0.0, 0.02), home, ((0.7, 0.3), (0.8, -0.3), (1.1, 0.0), (0.4, 0.5)))


def test_attack_targets_see_the_ball_keep_apart_and_follow_field_positions():
    w = _attack_world()
    plan = plan_step(w).plan
    assert plan.mode is Mode.ATTACK and plan.kicker == 4
    goto = [r for r in plan.robots if r.command is Command.GOTO and r.role is not Role.GOALIE]
    assert len(goto) == 3
    ball = (w.ball.x_m, w.ball.y_m)
    others = [(r.x_m, r.y_m) for r in w.home] + [(o.x_m, o.y_m) for o in w.opponents]
    for robot in goto:
        target = (robot.target_x_m, robot.target_y_m)
        me = w.robot(robot.id)
        for other in others:
            if other != (me.x_m, me.y_m) and math.dist(other, ball) > 0.15:
                assert _segment_distance(other, ball, target) > 0.05, (robot.role, other, target)
    targets = [(r.target_x_m, r.target_y_m) for r in goto]
    for i, a in enumerate(targets):
        for b in targets[i + 1 :]:
            assert math.dist(a, b) > 0.3
    by_role = {r.role: r for r in goto}
    assert by_role[Role.LEFT_WING].target_y_m > 0.1
    assert by_role[Role.RIGHT_WING].target_y_m < -0.1
    assert by_role[Role.DEFENDER].target_x_m < 0.0


def test_in_defence_robots_mark_up_between_an_opponent_and_the_home_goal():
    home = team((-0.9, 0.3), (-0.2, 0.55), (-0.2, -0.55), (-0.4, 0.0))
    opponents = ((0.10, 0.02), (-0.35, 0.45), (-0.45, -0.40), (0.6, 0.0))
    w = world((0.2, 0.0), home, opponents)
    plan = plan_step(w).plan
    assert plan.mode is Mode.DEFEND
    goal = w.field.home_goal_m
    marked = set()
    for robot in plan.robots:
        if robot.command is not Command.GOTO or robot.role is Role.GOALIE:
            continue
        target = (robot.target_x_m, robot.target_y_m)
        on_line = [
            i
            for i, opp in enumerate(opponents)
            if _segment_distance(target, (opp[0], opp[1]), goal) < 0.12
            and math.dist(target, goal) < math.dist(opp, goal)
        ]
        assert on_line, (robot.id, target)
        marked.update(on_line)
    assert len(marked) >= 2  # different robots mark different opponents


def test_the_same_world_always_gives_the_same_plan():
    w = _attack_world()
    first = plan_step(w).plan
    for _ in range(3):
        again = Planner().step(w)
        assert again.robots == first.robots and again.kicker == first.kicker
    assert plan_step(w, use_fast=False).plan.robots == first.robots


def test_an_unseen_ball_holds_the_formation():
    w = world(None, team((0.3, 0.1), (0.5, 0.5), (0.4, -0.3), (0.9, 0.0)))
    plan = plan_step(w).plan
    assert plan.kicker is None and plan.notes
    for robot in plan.robots:
        fx, fy = FORMATION[robot.role]
        if robot.role is not Role.GOALIE:
            assert robot.target_x_m == pytest.approx(fx * w.field.half_length_m)
            assert robot.target_y_m == pytest.approx(fy * w.field.half_width_m)
        assert robot.command is Command.GOTO


def test_missing_robots_still_give_a_sensible_plan():
    only_goalie = world((0.5, 0.0), team())
    plan = plan_step(only_goalie).plan
    assert plan.kicker is None and [r.id for r in plan.robots] == [0]
    no_goalie = world((0.5, 0.0), team((0.2, 0.0), (0.0, 0.4), goalie=None))
    plan = plan_step(no_goalie).plan
    assert plan.kicker == 1 and {r.id for r in plan.robots} == {1, 2}
    nobody = world((0.5, 0.0), ())
    assert plan_step(nobody).plan.robots == ()


def test_the_goalie_tracks_the_ball_along_its_mouth_and_clears_from_its_area():
    home = team((0.0, 0.3))
    follow = plan_step(world((-0.3, 0.12), home)).plan.for_robot(0)
    assert follow.command is Command.GOTO and follow.target_y_m == pytest.approx(0.12)
    assert follow.target_x_m < -1.2
    wide = plan_step(world((-0.3, 0.7), home)).plan.for_robot(0)
    assert wide.target_y_m < 0.25  # stays within its goal mouth
    clear = plan_step(world((-1.25, -0.1), home)).plan.for_robot(0)
    assert clear.command is Command.KICK and clear.target_x_m > -0.5 and clear.target_y_m < 0


def test_ball_control_has_hysteresis():
    home = (HomeRobot(1, 0.0, 0.0, 0.0, Role.CENTRE), HomeRobot(2, -0.6, 0.3, 0.0, Role.DEFENDER))
    planner = Planner()
    # We are clearly nearer: attack.
    assert planner.step(world((0.1, 0.0), home, ((0.5, 0.0),))).mode is Mode.ATTACK
    # The opponent is now slightly nearer (within the lose margin): we keep attacking.
    assert planner.step(world((0.26, 0.0), home, ((0.5, 0.0),))).mode is Mode.ATTACK
    # Clearly nearer to them: defend, and the same contested ball keeps us defending.
    assert planner.step(world((0.4, 0.0), home, ((0.5, 0.0),))).mode is Mode.DEFEND
    assert planner.step(world((0.26, 0.0), home, ((0.5, 0.0),))).mode is Mode.DEFEND

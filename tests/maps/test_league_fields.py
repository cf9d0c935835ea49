"""The planner on league fields (division A, 12 x 9 m with 11 robots a side; division B, 9 x 6 m
with 6): the scenario properties of the '98 field hold there too, with the grid league vision
gives and the roles league teams get (docs/planner.md, "League-sized fields")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from server.field import FieldSpec
from server.league.decode import league_grid
from server.league.roles import assign_roles
from server.maps.field_scale import (
    PARAM_SCALES,
    Scale,
    factors,
    field_params,
    field_ratio,
    spacing_ratio,
)
from server.maps.params import DEFAULT_PARAMS, PARAM_NAMES
from server.maps.planner import plan_step
from server.world import Ball, Command, HomeRobot, Mode, Opponent, Role, WorldState

LEAGUE_ROBOT_RADIUS_M = 0.09


def _division(length_m, width_m, goal_m, defence_m):
    nx, ny = league_grid(length_m, width_m)
    return FieldSpec(
        length_m,
        width_m,
        goal_m,
        0.18,
        nx=nx,
        ny=ny,
        defence_depth_m=defence_m[0],
        defence_width_m=defence_m[1],
    )


DIVISIONS = {
    "A": (_division(12.0, 9.0, 1.8, (1.8, 3.6)), 11),
    "B": (_division(9.0, 6.0, 1.0, (1.0, 2.0)), 6),
}


def _at(spec, fx, fy):
    """A point given in fractions of the half length and half width."""
    return (fx * spec.half_length_m, fy * spec.half_width_m)


def _team(spec, points, goalie=(-0.97, 0.0)):
    """Home robots with league roles: id 0 the goalie, then ids 1.. at ``points`` (metres)."""
    roles = assign_roles(range(len(points) + 1))
    home = [HomeRobot(0, *_at(spec, *goalie), 0.0, roles[0])]
    home += [HomeRobot(i + 1, x, y, 0.0, roles[i + 1]) for i, (x, y) in enumerate(points)]
    return tuple(home)


def _world(spec, ball, home, opponents=()):
    return WorldState(Ball(*ball), home, tuple(Opponent(x, y) for x, y in opponents), field=spec)


def _random_world(spec, n, rng):
    def point(fx=0.95, fy=0.95):
        return (
            float(rng.uniform(-fx, fx)) * spec.half_length_m,
            float(rng.uniform(-fy, fy)) * spec.half_width_m,
        )

    home = _team(spec, [point() for _ in range(n - 1)])
    return _world(spec, point(0.9, 0.9), home, [point() for _ in range(n)])


def _segment_distance(p, a, b):
    (ax, ay), (bx, by), (px, py) = a, b, p
    vx, vy = bx - ax, by - ay
    length2 = vx * vx + vy * vy
    t = 0.0 if length2 == 0 else min(max(((px - ax) * vx + (py - ay) * vy) / length2, 0.0), 1.0)
    return math.hypot(ax + t * vx - px, ay + t * vy - py)


def test_every_parameter_says_whether_it_is_about_robots_or_the_field():
    assert set(PARAM_SCALES) == PARAM_NAMES
    # The '98 field plays the weights as they are set.
    assert field_params(DEFAULT_PARAMS, FieldSpec()) is DEFAULT_PARAMS
    spec, _ = DIVISIONS["A"]
    p = field_params(DEFAULT_PARAMS, spec)
    s = field_ratio(spec)
    assert 4.5 < s < 5.5  # 108 m^2 against 4.2 m^2
    # A robot is the same size on any field; distances across the field grow with it.
    assert p.mark_distance_m == DEFAULT_PARAMS.mark_distance_m
    assert p.control_gain_margin_m == DEFAULT_PARAMS.control_gain_margin_m
    assert p.position_mask_falloff_m == pytest.approx(DEFAULT_PARAMS.position_mask_falloff_m * s)
    # Regions between robots grow with the room each robot has: 11 a side share the field.
    assert 1 < spacing_ratio(spec) < s
    assert p.defend_home_radius_m == pytest.approx(
        DEFAULT_PARAMS.defend_home_radius_m * spacing_ratio(spec)
    )
    assert p.kick_dish_per_m2 == pytest.approx(DEFAULT_PARAMS.kick_dish_per_m2 / s**2)
    # A robot-sized region spans as many cells of the coarser league grid as of the '98 one.
    ref = FieldSpec()
    ref_cells = DEFAULT_PARAMS.kick_opponent_radius_m / math.sqrt(ref.cell_w_m * ref.cell_h_m)
    cells = p.kick_opponent_radius_m / math.sqrt(spec.cell_w_m * spec.cell_h_m)
    assert cells == pytest.approx(ref_cells)
    # The geometry's defence area is the goal area, a robot's body kept out of it.
    assert p.goal_area_depth_m > spec.defence_depth_m
    assert p.goal_area_half_width_m > spec.defence_width_m / 2
    # A weight tuned on the '98 field carries over in proportion.
    tuned = DEFAULT_PARAMS.updated({"base_corner_radius_m": 0.5})
    assert field_params(tuned, spec).base_corner_radius_m == pytest.approx(0.5 * s)
    assert factors(spec)[Scale.NONE] == 1.0
    # Derived once: a derived set passed on (plan to inspection) is not scaled again.
    assert field_params(p, spec) is p
    with pytest.raises(ValueError, match="another field"):
        field_params(p, DIVISIONS["B"][0])


@pytest.mark.parametrize("use_fast", [True, False])
@pytest.mark.parametrize("division", list(DIVISIONS))
def test_in_an_open_field_the_kick_goes_towards_the_goal_and_far(division, use_fast):
    spec, _ = DIVISIONS[division]
    for fx, fy in [(0.0, 0.0), (-0.45, 0.5), (0.35, -0.65), (-0.75, -0.8)]:
        ball = _at(spec, fx, fy)
        home = _team(
            spec, [(ball[0] - 0.12, ball[1]), _at(spec, -0.45, 0.6), _at(spec, -0.45, -0.6)]
        )
        plan = plan_step(_world(spec, ball, home), use_fast=use_fast).plan
        assert plan.kicker == 1
        kicker = plan.for_robot(1)
        target = (kicker.target_x_m, kicker.target_y_m)
        # Not a small field's kick of a few centimetres: a fifth of the field at least.
        assert math.dist(target, ball) > 0.2 * spec.length_m, (ball, target)
        assert target[0] > ball[0]
        heading = math.atan2(target[1] - ball[1], target[0] - ball[0])
        assert abs(heading) < math.radians(50), (ball, target)


@pytest.mark.parametrize("division", list(DIVISIONS))
def test_the_kicker_is_the_field_robot_nearest_the_ball_and_its_line_misses_opponents(division):
    spec, n = DIVISIONS[division]
    rng = np.random.default_rng(11)
    for _ in range(25):
        w = _random_world(spec, n, rng)
        plan = plan_step(w).plan
        ball = (w.ball.x_m, w.ball.y_m)
        field_robots = [r for r in w.home if r.role is not Role.GOALIE]
        kicker = plan.for_robot(plan.kicker)
        assert kicker is not None and kicker.command is Command.KICK
        if kicker.role is Role.GOALIE:  # the ball is in its area: it clears
            assert -spec.half_length_m < ball[0] < -spec.half_length_m + 1.0 + spec.defence_depth_m
            continue
        nearest = min(math.dist(ball, (r.x_m, r.y_m)) for r in field_robots)
        me = w.robot(plan.kicker)
        assert math.dist(ball, (me.x_m, me.y_m)) == pytest.approx(nearest)
        target = (kicker.target_x_m, kicker.target_y_m)
        for opp in w.opponents:
            if math.dist((opp.x_m, opp.y_m), ball) > 2 * LEAGUE_ROBOT_RADIUS_M:
                miss = _segment_distance((opp.x_m, opp.y_m), ball, target)
                assert miss > LEAGUE_ROBOT_RADIUS_M, (ball, opp, target)


@pytest.mark.parametrize("division", list(DIVISIONS))
def test_no_two_robots_on_one_point_targets_on_the_field_goalie_in_its_area(division):
    spec, n = DIVISIONS[division]
    area_x_m = -spec.half_length_m + spec.defence_depth_m
    rng = np.random.default_rng(5)
    for _ in range(30):
        w = _random_world(spec, n, rng)
        plan = plan_step(w).plan
        ball = (w.ball.x_m, w.ball.y_m)
        assert len(plan.robots) == n
        sent = {
            r.id: ball if r.command is Command.KICK else (r.target_x_m, r.target_y_m)
            for r in plan.robots
        }
        points = list(sent.values())
        for i, a in enumerate(points):
            for b in points[i + 1 :]:
                assert math.dist(a, b) >= 2 * LEAGUE_ROBOT_RADIUS_M, (a, b)
        for robot in plan.robots:
            x_m, y_m = sent[robot.id]
            assert spec.inside_walls(x_m, y_m), (robot, spec)
            in_area = x_m < area_x_m and abs(y_m) < spec.defence_width_m / 2
            if robot.role is Role.GOALIE:
                assert in_area, robot
            elif robot.command is Command.GOTO:
                # Field robots keep their whole body out of the defence area.
                assert not x_m < area_x_m + LEAGUE_ROBOT_RADIUS_M - 0.02 or abs(y_m) >= (
                    spec.defence_width_m / 2 + LEAGUE_ROBOT_RADIUS_M - 0.02
                ), robot


@pytest.mark.parametrize("division", list(DIVISIONS))
def test_in_defence_robots_mark_different_opponents_from_the_goal_side(division):
    spec, n = DIVISIONS[division]
    goal = spec.home_goal_m
    rng = np.random.default_rng(3)
    robots = marking = distinct = 0
    for _ in range(8):
        home = _team(
            spec,
            [_at(spec, rng.uniform(-0.8, 0.1), rng.uniform(-0.8, 0.8)) for _ in range(n - 1)],
        )
        opponents = [_at(spec, rng.uniform(-0.7, 0.3), rng.uniform(-0.8, 0.8)) for _ in range(n)]
        ball = (opponents[0][0] - 0.1, opponents[0][1])  # theirs
        plan = plan_step(_world(spec, ball, home, opponents)).plan
        assert plan.mode is Mode.DEFEND
        goto = [r for r in plan.robots if r.command is Command.GOTO and r.role is not Role.GOALIE]
        marked: set[int] = set()
        for robot in goto:
            target = (robot.target_x_m, robot.target_y_m)
            # Marking: a few cells from an opponent, on its goal side.
            near = [
                i
                for i, opp in enumerate(opponents)
                if math.dist(target, opp) < 0.6 and math.dist(target, goal) < math.dist(opp, goal)
            ]
            marking += bool(near)
            marked.update(near)
        robots += len(goto)
        distinct += len(marked)
    assert marking >= 0.8 * robots, (marking, robots)
    assert distinct >= 0.7 * robots, (distinct, robots)  # not all on the ball's attacker

"""The field interactions that make the planner play as a team (docs/planner.md, "Playing as a
team"), each on a world an operator would recognise, on the fast path and the reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from server.maps.fields import kick_to_field
from server.maps.params import DEFAULT_PARAMS
from server.maps.planner import Planner, plan_step
from server.world import Command, Mode, Role
from tests.maps.worlds import team, world

BLOCKS = ((1.22, 0.08), (0.90, 0.22), (0.90, -0.22), (0.35, 0.45), (0.35, -0.45))
ROBOT_WIDTH_M = 0.15

WORLDS = {
    "attack": world(
        (0.0, 0.02),
        team((-0.7, 0.0), (0.1, 0.45), (0.1, -0.45), (0.05, 0.0)),
        ((0.7, 0.3), (0.8, -0.3), (1.1, 0.0), (0.4, 0.5)),
    ),
    "defence near the home goal": world(
        (-0.9, 0.1),
        team((-0.6, 0.0), (-0.4, 0.4), (-0.4, -0.4), (-0.2, 0.0)),
        ((-0.8, 0.15), (-0.7, -0.3), (-0.3, 0.3), (0.2, 0.0)),
    ),
    "defence beside a block": world(
        (0.62, -0.42), team((-0.5, 0.0), (0.0, 0.4), (0.0, -0.4), (0.2, 0.0)), BLOCKS
    ),
    "left wall": world(
        (0.4, 0.72),
        team((-0.6, 0.0), (0.1, 0.5), (0.1, -0.5), (0.25, 0.68)),
        ((0.55, 0.7), (0.9, 0.2)),
    ),
}


def _points_sent_to(plan, w):
    """Where every robot is going: a go-to robot to its target, a kicker to the ball."""
    ball = (w.ball.x_m, w.ball.y_m)
    return {
        r.id: ball if r.command is Command.KICK else (r.target_x_m, r.target_y_m)
        for r in plan.robots
    }


@pytest.mark.parametrize("use_fast", [True, False])
@pytest.mark.parametrize("name", list(WORLDS))
def test_no_two_robots_are_sent_within_a_robot_width_of_each_other(name, use_fast):
    w = WORLDS[name]
    points = list(_points_sent_to(plan_step(w, use_fast=use_fast).plan, w).values())
    for i, a in enumerate(points):
        for b in points[i + 1 :]:
            assert math.dist(a, b) >= ROBOT_WIDTH_M, (name, a, b)


def test_no_two_robots_share_a_point_on_random_worlds():
    rng = np.random.default_rng(13)
    for _ in range(80):

        def point():
            return (float(rng.uniform(-1.25, 1.25)), float(rng.uniform(-0.7, 0.7)))

        w = world(
            point(), team(point(), point(), point(), point()), tuple(point() for _ in range(5))
        )
        points = list(_points_sent_to(plan_step(w).plan, w).values())
        for i, a in enumerate(points):
            for b in points[i + 1 :]:
                assert math.dist(a, b) >= ROBOT_WIDTH_M, (w, a, b)


@pytest.mark.parametrize("use_fast", [True, False])
def test_defence_beside_a_block_marks_different_points(use_fast):
    # The case: the defender and both wings were all sent to one cell.
    w = WORLDS["defence beside a block"]
    plan = plan_step(w, use_fast=use_fast).plan
    assert plan.mode is Mode.DEFEND
    goto = [r for r in plan.robots if r.command is Command.GOTO and r.role is not Role.GOALIE]
    assert len({(round(r.target_x_m, 3), round(r.target_y_m, 3)) for r in goto}) == len(goto)


@pytest.mark.parametrize("use_fast", [True, False])
def test_the_kickers_shadow_does_not_send_the_defender_up_field(use_fast):
    # Ball near the opponent goal, the kicker 0.12 m behind it: the defender stays home
    # ("the defender would usually hover back towards the goalkeeper", paper 4.1).
    w = world((1.2, 0.3), team((-0.5, 0.0), (0.5, 0.4), (0.5, -0.4), (1.08, 0.3)))
    plan = plan_step(w, use_fast=use_fast).plan
    assert plan.kicker == 4
    defender = plan.for_robot(1)
    assert defender.target_x_m < 0.0, defender


def test_the_kicker_casts_no_shadow_but_an_opponent_does():
    # Support robots' clear path ignores the kicker: the cells behind it stay open.
    w = world((0.0, 0.0), team((-0.6, 0.0), (0.4, 0.4), (0.4, -0.4), (-0.12, 0.0)))
    result = plan_step(w, inspect=True)
    assert result.plan.kicker == 4
    fields = result.fields
    assert fields is not None
    clear = dict(fields.attack_goto[1].elements)["clear path to ball"]
    behind = w.field.cell_of(-0.5, 0.0)
    assert clear[behind] == 0.0
    blocked = world((0.0, 0.0), w.home, ((-0.12, 0.0),))
    clear = dict(plan_step(blocked, inspect=True).fields.attack_goto[1].elements)[
        "clear path to ball"
    ]
    assert clear[behind] == DEFAULT_PARAMS.clear_path_height


def test_high_value_continuation_adds_only_along_an_occluded_ray():
    w = world((0.0, 0.0), team(), ((0.5, 0.0),))
    hvc = dict(kick_to_field(w, (0.0, 0.0), DEFAULT_PARAMS).elements)["high value continuation"]
    spec = w.field
    # Behind the opponent, out to the boundary: raised by about the opponent's peak.
    for x_m in (0.7, 1.0, 1.3):
        assert hvc[spec.cell_of(x_m, 0.0)] > 0.5 * DEFAULT_PARAMS.kick_opponent_height
    # Behind the ball and beside the opponent: nothing added (the ramp is not doubled).
    for point in ((-0.8, 0.0), (-0.3, 0.5), (0.5, 0.6), (0.3, -0.6)):
        assert hvc[spec.cell_of(*point)] == 0.0, point
    empty = world((0.0, 0.0), team())
    hvc = dict(kick_to_field(empty, (0.0, 0.0), DEFAULT_PARAMS).elements)["high value continuation"]
    assert not hvc.any()


@pytest.mark.parametrize("use_fast", [True, False])
def test_with_the_ball_in_the_goal_area_the_goalie_is_the_one_kicker(use_fast):
    home = team((-0.8, 0.0), (-0.5, 0.4), (-0.5, -0.4), (-1.0, -0.1))
    planner = Planner(use_fast=use_fast)
    near = world((-1.05, -0.1), home, ((-0.7, 0.0),))
    assert planner.step(near).kicker == 4  # just outside the area: the field robot kicks
    plan = planner.step(world((-1.25, -0.1), home, ((-0.7, 0.0),)))
    kicks = [r.id for r in plan.robots if r.command is Command.KICK]
    assert kicks == [0] and plan.kicker == 0  # hysteresis does not keep robot 4 kicking


def test_a_small_change_of_the_attack_dish_moves_the_targets_a_little():
    # The ramp and a linear dish cancelled at 14.6 u/m, so one slider step flipped the wings;
    # with the bowl a step of the dish moves no target more than a couple of cells.
    w = WORLDS["attack"]
    before = plan_step(w).plan
    step = DEFAULT_PARAMS.updated({"attack_dish_per_m2": DEFAULT_PARAMS.attack_dish_per_m2 + 0.5})
    after = plan_step(w, step).plan
    for a, b in zip(before.robots, after.robots, strict=True):
        assert math.dist((a.target_x_m, a.target_y_m), (b.target_x_m, b.target_y_m)) < 0.2

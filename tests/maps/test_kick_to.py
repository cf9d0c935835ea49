"""Where a kick goes (docs/planner.md, "Where a kick goes"): the kick-to field's elements behind
the ball and against too short a kick, on worlds a coach would recognise, on the fast path and
the reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from server.maps.fields import kick_to_field
from server.maps.params import DEFAULT_PARAMS
from server.maps.planner import plan_step
from server.world import Command
from tests.maps.worlds import team, world

BLOCKS = ((1.22, 0.08), (0.90, 0.22), (0.90, -0.22), (0.35, 0.45), (0.35, -0.45))
# The short-kick penalty is off by default (the A/B in docs/planner.md); these worlds are why
# an operator would turn it on.
SHORT = DEFAULT_PARAMS.updated({"kick_short_height": 20.0, "kick_short_radius_m": 0.25})


def _kick(ball, opponent, use_fast, params=DEFAULT_PARAMS):
    """The kick target the planner gives the robot just behind the ball, with the blocks and
    one more opponent."""
    home = team((-0.7, 0.3), (0.1, 0.45), (0.1, -0.45), (ball[0] - 0.12, ball[1]))
    plan = plan_step(world(ball, home, (opponent, *BLOCKS)), params, use_fast=use_fast).plan
    (kicker,) = [r for r in plan.robots if r.command is Command.KICK]
    assert kicker.id == 4
    return (kicker.target_x_m, kicker.target_y_m)


@pytest.mark.parametrize("use_fast", [True, False])
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_from_our_half_beside_an_opponent_the_kick_goes_forward_and_far(side, use_fast):
    # The opponent stands ahead of the ball and to its inside; without the short-kick penalty
    # the kick target is 0.13 m from the ball (the ball's own cell's neighbour): no clearance.
    ball = (-0.75, -0.6 * side)
    target = _kick(ball, (-0.644, -0.494 * side), use_fast, SHORT)
    assert target[0] - ball[0] > 1.0
    assert math.dist(target, ball) > 1.0
    plain = _kick(ball, (-0.644, -0.494 * side), use_fast)
    assert plain[0] - ball[0] > 0.0  # forward, but no real kick
    assert math.dist(plain, ball) < 0.15


@pytest.mark.parametrize("use_fast", [True, False])
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_at_the_wall_with_an_opponent_ahead_the_kick_clears_and_does_not_go_back(side, use_fast):
    # Every forward line is in the opponent's shadow; without the short-kick penalty the target
    # is the ball's own cell (0.01 m away), which is no decision at all.
    ball = (-0.6, 0.72 * side)
    target = _kick(ball, (-0.4, 0.6 * side), use_fast, SHORT)
    assert math.dist(target, ball) >= SHORT.kick_short_radius_m
    assert target[0] - ball[0] > -0.05
    assert _kick(ball, (-0.4, 0.6 * side), use_fast)[0] - ball[0] > -0.05


@pytest.mark.parametrize("use_fast", [True, False])
def test_along_either_wall_past_the_blocks_no_kick_goes_backwards(use_fast):
    for x_m in np.arange(-1.0, 1.21, 0.2):
        for y_m in (0.72, -0.72):
            ball = (float(x_m), y_m)
            target = _kick(ball, (-1.2, 0.0), use_fast)  # the extra opponent far behind
            assert target[0] - ball[0] > -0.05, ball
            assert math.dist(target, ball) >= 0.25, ball


def test_behind_the_ball_is_the_base_fields_rise_back_from_the_ball_and_nothing_ahead():
    w = world((0.0, 0.0), team(), ((0.5, 0.0),))
    field = kick_to_field(w, (0.0, 0.0), DEFAULT_PARAMS)
    behind = dict(field.elements)["behind the ball"]
    spec = w.field
    base_at_ball = dict(field.elements)["base field"][spec.cell_of(0.0, 0.0)]
    ramp_per_m = DEFAULT_PARAMS.base_ramp_height / spec.length_m
    # Level with the ball and ahead of it: nothing, whatever the opponent does there.
    for point in ((0.0, 0.0), (0.0, 0.6), (0.7, 0.0), (1.2, -0.5), (0.4, 0.6)):
        assert behind[spec.cell_of(*point)] == 0.0, point
    # Behind: the ramp's rise from the ball to the cell, times the gain.
    for x_m in (-0.3, -0.8, -1.2):
        iy, ix = spec.cell_of(x_m, 0.2)
        rise = dict(field.elements)["base field"][iy, ix] - base_at_ball
        assert behind[iy, ix] == pytest.approx(DEFAULT_PARAMS.kick_behind_gain * rise)
        assert rise == pytest.approx(ramp_per_m * (0.0 - spec.centre_of(iy, ix)[0]), abs=0.8)
    off = kick_to_field(w, (0.0, 0.0), DEFAULT_PARAMS.updated({"kick_behind_gain": 0.0}))
    assert not dict(off.elements)["behind the ball"].any()


def test_the_short_kick_penalty_is_highest_at_the_ball_and_gone_beyond_its_reach():
    w = world((0.3, 0.1), team())
    short = dict(kick_to_field(w, (0.3, 0.1), SHORT).elements)["short kick"]
    spec = w.field
    x_m, y_m = spec.cell_centres()
    distance_m = np.hypot(x_m - 0.3, y_m - 0.1)
    radius_m = SHORT.kick_short_radius_m
    assert (short[distance_m >= radius_m] == 0.0).all()
    assert (short[distance_m < radius_m] > 0.0).all()
    assert short.max() <= SHORT.kick_short_height
    assert short[spec.cell_of(0.3, 0.1)] == short.max()

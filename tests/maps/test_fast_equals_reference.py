"""The numba fast path is the numpy reference, faster: same targets and the same fields."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings

from server.maps import fast
from server.maps.control import select_kicker
from server.maps.fields import attack_goto_field, defend_goto_field, kick_to_field
from server.maps.planner import PlannerMemory, plan_step
from server.world import Mode, Role
from tests.maps.worlds import params_sets, worlds

SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(world=worlds(), params=params_sets())
def test_fast_and_reference_plans_are_identical(world, params):
    for memory in (
        PlannerMemory(),
        PlannerMemory(Mode.DEFEND, None),
        PlannerMemory(Mode.ATTACK, 4),
    ):
        fast_plan = plan_step(world, params, memory, use_fast=True).plan
        reference = plan_step(world, params, memory, use_fast=False).plan
        assert fast_plan.robots == reference.robots
        assert (fast_plan.mode, fast_plan.kicker) == (reference.mode, reference.kicker)


@SETTINGS
@given(world=worlds(), params=params_sets())
def test_fast_working_fields_equal_the_reference_to_float_tolerance(world, params):
    if world.ball is None:
        return
    ball = (world.ball.x_m, world.ball.y_m)
    field_robots = [r for r in world.home if r.role is not Role.GOALIE]
    kicker = select_kicker(ball, field_robots, None, params)
    goto = [r for r in field_robots if r.id != kicker]
    for mode in (Mode.ATTACK, Mode.DEFEND):
        totals = np.full((1 + len(goto), *world.field.shape), np.nan)
        fast.plan_targets(world, ball, params, kicker, mode, totals)
        if kicker is not None:
            np.testing.assert_allclose(
                totals[0], kick_to_field(world, ball, params).total, rtol=1e-12, atol=1e-9
            )
        for n, robot in enumerate(goto, start=1):
            if mode is Mode.ATTACK:
                reference = attack_goto_field(world, ball, robot, params)
            else:
                reference = defend_goto_field(world, robot, params)
            np.testing.assert_allclose(totals[n], reference.total, rtol=1e-12, atol=1e-9)

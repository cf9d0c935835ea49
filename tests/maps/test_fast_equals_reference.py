"""The numba fast path is the numpy reference, faster: same targets and the same fields."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from server.maps import fast
from server.maps.control import select_kicker
from server.maps.fields import kick_to_field
from server.maps.goalie import goalie_plan
from server.maps.planner import PlannerMemory, plan_step
from server.maps.team import first_placed, support_targets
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
def test_fast_working_fields_and_targets_equal_the_reference(world, params):
    if world.ball is None:
        return
    ball = (world.ball.x_m, world.ball.y_m)
    field_robots = [r for r in world.home if r.role is not Role.GOALIE]
    kicker = select_kicker(ball, field_robots, None, params)
    goalie = next((r for r in world.home if r.role is Role.GOALIE), None)
    goalie_target = None if goalie is None else goalie_plan(world.field, goalie, world.ball, params)
    goto = [r for r in field_robots if r.id != kicker]
    for mode in (Mode.ATTACK, Mode.DEFEND):
        totals = np.full((1 + len(goto), *world.field.shape), np.nan)
        kick_target, fast_targets = fast.plan_targets(world, ball, params, kicker, mode, totals)
        if kicker is not None:
            kick = kick_to_field(world, ball, params)
            np.testing.assert_allclose(totals[0], kick.total, rtol=1e-12, atol=1e-9)
            assert kick_target == world.field.centre_of(*kick.chosen)
        placed = first_placed(ball, goalie_target, kicker)
        targets, fields = support_targets(world, ball, params, kicker, mode, placed)
        assert fast_targets == targets
        for n, robot in enumerate(goto, start=1):
            np.testing.assert_allclose(totals[n], fields[robot.id].total, rtol=1e-12, atol=1e-9)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    world=worlds(max_home=7, max_opponents=7),
    params=params_sets(),
    still=st.sets(st.integers(0, 6)),
)
def test_fast_and_reference_agree_with_the_monitor_and_reallocation_on(world, params, still):
    # A sequence: the robots in ``still`` never move, the others walk towards their targets;
    # health turns suspect, failed or ineffective, roles move, and the two paths stay equal.
    params = params.updated({"reallocation": 1.0})
    fast_memory = reference_memory = None
    home = world.home
    seen = set()
    for frame in range(9):
        now = replace(world, home=home, t_ns=frame * 450_000_000)
        fast_result = plan_step(now, params, fast_memory, use_fast=True)
        reference = plan_step(now, params, reference_memory, use_fast=False)
        assert fast_result.plan.robots == reference.plan.robots
        assert (fast_result.plan.mode, fast_result.plan.kicker) == (
            reference.plan.mode,
            reference.plan.kicker,
        )
        # The memory too: the monitor's watches and the roles given, whatever path made them.
        assert dict(fast_result.memory.watches or {}) == dict(reference.memory.watches or {})
        assert dict(fast_result.memory.roles or {}) == dict(reference.memory.roles or {})
        fast_memory, reference_memory = fast_result.memory, reference.memory
        seen.update(r.health for r in fast_result.plan.robots)
        by_id = {r.id: r for r in fast_result.plan.robots}
        home = tuple(
            r if n in still or r.id not in by_id else replace(
                r,
                x_m=(r.x_m + by_id[r.id].target_x_m) / 2,
                y_m=(r.y_m + by_id[r.id].target_y_m) / 2,
            )
            for n, r in enumerate(home)
        )  # fmt: skip
    event(f"health seen: {sorted(seen)}")

"""MAPS's main loop (paper §3.3, Algorithm 1): one plan per vision frame.

For each field robot: the best one to kick the ball gets ``kick`` with the "kick to" field's
target; every other field robot gets ``goto`` with the attack "go to" field's target when we are
in control of the ball, or the defence one when we are not. The goalie is excluded from MAPS and
runs its own behaviour (``server.maps.goalie``). ``plan_step`` is a pure function: the only
memory between frames (ball-control mode and kicker, for hysteresis) goes in and comes out.
"""

from __future__ import annotations

import time
from collections.abc import Collection
from dataclasses import dataclass, field
from typing import NamedTuple

from server.field import FieldSpec
from server.maps import fast
from server.maps.control import decide
from server.maps.fields import (
    WorkingField,
    action_selection_field,
    attack_goto_field,
    defend_goto_field,
    intercept_towards_home_goal,
    keep_out_of_goal_area,
    kick_to_field,
)
from server.maps.goalie import goalie_plan
from server.maps.params import DEFAULT_PARAMS, Params
from server.world import Ball, Command, HomeRobot, Mode, Opponent, Plan, RobotPlan, Role, WorldState

Point = tuple[float, float]

# Where each role waits while the ball is unseen, in fractions of the half length and width.
FORMATION: dict[Role, tuple[float, float]] = {
    Role.GOALIE: (-0.94, 0.0),
    Role.DEFENDER: (-0.55, 0.0),
    Role.LEFT_WING: (0.0, 0.5),
    Role.RIGHT_WING: (0.0, -0.5),
    Role.CENTRE: (0.2, 0.0),
}


class PlannerMemory(NamedTuple):
    """What the planner carries from one frame to the next (a NamedTuple: built every frame)."""

    mode: Mode | None = None
    kicker: int | None = None


_NO_MEMORY = PlannerMemory()

FieldId = tuple[str, int | None]
"""One working field: its kind and, for the per-robot kinds, the robot (``("kick_to", None)``,
``("attack_goto", 3)``); each costs one reference computation, elements included."""
Wanted = bool | Collection[FieldId]
"""Which working fields a plan should also inspect: all (True), none (False) or those named."""


@dataclass(frozen=True, slots=True)
class Inspection:
    """Every working field, with each element's contribution, for the dashboard and tests."""

    action_selection: WorkingField | None
    kick_to: WorkingField | None
    attack_goto: dict[int, WorkingField] = field(default_factory=dict)
    defend_goto: dict[int, WorkingField] = field(default_factory=dict)


class PlanResult(NamedTuple):
    plan: Plan
    memory: PlannerMemory
    fields: Inspection | None = None


def plan_step(
    world: WorldState,
    params: Params = DEFAULT_PARAMS,
    memory: PlannerMemory | None = None,
    *,
    use_fast: bool = True,
    inspect: Wanted = False,
) -> PlanResult:
    """One pass of Algorithm 1 over a world snapshot.

    ``use_fast`` picks the numba kernels (proven equal to the numpy reference); ``inspect`` also
    returns the working fields it names (every one for True) with their elements, which the hot path
    otherwise skips.
    """
    start_ns = time.perf_counter_ns()
    memory = memory or _NO_MEMORY
    if use_fast and world.ball is not None:
        # The whole frame in one kernel call, proven equal to the reference below.
        robots, kicker, mode = fast.plan_frame(
            world, world.ball, params, memory.mode, memory.kicker
        )
        plan = Plan(mode, kicker, robots, (time.perf_counter_ns() - start_ns) / 1000.0)
        fields = inspect_fields(world, params, inspect) if inspect else None
        return PlanResult(plan, PlannerMemory(mode, kicker), fields)
    spec = world.field
    goalie: HomeRobot | None = None
    field_robots: list[HomeRobot] = []
    for robot in world.home:
        if robot.role is Role.GOALIE:
            goalie = robot
        else:
            field_robots.append(robot)
    plans: dict[int, RobotPlan] = {}
    if goalie is not None:
        plans[goalie.id] = goalie_plan(spec, goalie, world.ball, params)

    if world.ball is None:
        for robot in field_robots:
            x_m, y_m = formation_point(spec, robot.role)
            plans[robot.id] = RobotPlan(robot.id, robot.role, Command.GOTO, x_m, y_m)
        plan = _finish(world, plans, memory.mode or Mode.DEFEND, None, start_ns)
        plan = Plan(plan.mode, None, plan.robots, plan.elapsed_us, ("ball unseen: formation",))
        return PlanResult(plan, PlannerMemory(memory.mode, None), None)

    ball = (world.ball.x_m, world.ball.y_m)
    kicker, mode = decide(ball, field_robots, world.opponents, memory.mode, memory.kicker, params)
    others = [robot for robot in field_robots if robot.id != kicker]
    kick_target, goto_targets = _reference_targets(world, ball, params, kicker, others, mode)
    for robot in field_robots:
        if robot.id == kicker:
            plans[kicker] = RobotPlan(kicker, robot.role, Command.KICK, *kick_target)
        else:
            plans[robot.id] = RobotPlan(robot.id, robot.role, Command.GOTO, *goto_targets[robot.id])
    plan = _finish(world, plans, mode, kicker, start_ns)
    fields = inspect_fields(world, params, inspect) if inspect else None
    return PlanResult(plan, PlannerMemory(mode, kicker), fields)


def _finish(
    world: WorldState, plans: dict[int, RobotPlan], mode: Mode, kicker: int | None, start_ns: int
) -> Plan:
    robots = tuple(plans[robot.id] for robot in world.home if robot.id in plans)
    return Plan(mode, kicker, robots, (time.perf_counter_ns() - start_ns) / 1000.0)


def formation_point(spec: FieldSpec, role: Role) -> Point:
    fx, fy = FORMATION[role]
    return (fx * spec.half_length_m, fy * spec.half_width_m)


def _reference_targets(
    world: WorldState,
    ball: Point,
    params: Params,
    kicker: int | None,
    others: list[HomeRobot],
    mode: Mode,
) -> tuple[Point, dict[int, Point]]:
    spec = world.field
    kick_target = (0.0, 0.0)
    if kicker is not None:
        kick = kick_to_field(world, ball, params)
        assert kick.chosen is not None
        kick_target = spec.centre_of(*kick.chosen)
    targets: dict[int, Point] = {}
    for robot in others:
        if mode is Mode.ATTACK:
            attack = attack_goto_field(world, ball, robot, params)
            assert attack.chosen is not None
            targets[robot.id] = keep_out_of_goal_area(spec, spec.centre_of(*attack.chosen), params)
        else:
            defend = defend_goto_field(world, robot, params)
            assert defend.chosen is not None
            marked = spec.centre_of(*defend.chosen)
            targets[robot.id] = intercept_towards_home_goal(spec, marked, params)
    return kick_target, targets


def inspect_fields(world: WorldState, params: Params, wanted: Wanted = True) -> Inspection:
    """The working fields ``wanted`` names (True: all four for every field robot, attack and
    defence both), by the reference, with the contribution of every element.

    Each field costs tens of microseconds, so only the ones someone looks at are computed: one
    viewer of ``kick_to`` must not pay for the ten per-robot fields."""
    if world.ball is None or not wanted:
        return Inspection(None, None)
    ball = (world.ball.x_m, world.ball.y_m)
    field_robots = [robot for robot in world.home if robot.role is not Role.GOALIE]

    def asked(kind: str, robot: int | None = None) -> bool:
        return wanted is True or (not isinstance(wanted, bool) and (kind, robot) in wanted)

    return Inspection(
        action_selection=(
            action_selection_field(world.field, ball) if asked("action_selection") else None
        ),
        kick_to=kick_to_field(world, ball, params) if asked("kick_to") else None,
        attack_goto={
            r.id: attack_goto_field(world, ball, r, params)
            for r in field_robots
            if asked("attack_goto", r.id)
        },
        defend_goto={
            r.id: defend_goto_field(world, r, params)
            for r in field_robots
            if asked("defend_goto", r.id)
        },
    )


def warm_up(params: Params = DEFAULT_PARAMS) -> None:
    """Compile (or load from numba's cache) every fast-path kernel by planning a small world in
    attack and in defence, so a match loop's first tick is as fast as the rest."""
    home = (
        HomeRobot(0, -1.2, 0.0, 0.0, Role.GOALIE),
        HomeRobot(1, -0.2, 0.0, 0.0, Role.CENTRE),
        HomeRobot(2, -0.6, 0.3, 0.0, Role.DEFENDER),
    )
    for opponent_x_m in (0.4, 0.05):  # we control the ball, then they do
        world = WorldState(Ball(0.1, 0.0), home, (Opponent(opponent_x_m, 0.0),))
        plan_step(world, params)


class Planner:
    """A stateful wrapper for a match loop: keeps the memory between ``step`` calls."""

    def __init__(self, params: Params = DEFAULT_PARAMS, *, use_fast: bool = True) -> None:
        self.params = params
        self.use_fast = use_fast
        self.memory = PlannerMemory()
        self.last_fields: Inspection | None = None

    def step(self, world: WorldState, *, inspect: Wanted = False) -> Plan:
        result = plan_step(world, self.params, self.memory, use_fast=self.use_fast, inspect=inspect)
        self.memory = result.memory
        self.last_fields = result.fields
        return result.plan

    def reset(self) -> None:
        self.memory = PlannerMemory()

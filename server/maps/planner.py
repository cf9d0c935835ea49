"""MAPS's main loop (paper §3.3, Algorithm 1): one plan per vision frame.

For each field robot: the best one to kick the ball gets ``kick`` with the "kick to" field's
target; every other field robot gets ``goto`` with the attack "go to" field's target when we are
in control of the ball, or the defence one when we are not. The goalie is excluded from MAPS and
runs its own behaviour (``server.maps.goalie``). Before it, the health monitor judges every robot
(``server.maps.health``) and reallocation shares the roles among the robots available
(``server.maps.roles``). ``plan_step`` is a pure function: the only memory between frames
(mode and kicker for hysteresis, the robots' watches and roles) goes in and comes out.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field, replace
from typing import NamedTuple

from server.maps.control import decide
from server.maps.field_scale import field_params
from server.maps.fields import (
    WorkingField,
    action_selection_field,
    attack_goto_field,
    defend_goto_field,
    kick_to_field,
)
from server.maps.goalie import goalie_plan
from server.maps.health import Watch, monitor
from server.maps.params import DEFAULT_PARAMS, Params
from server.maps.roles import FORMATION, assign_roles, formation_point
from server.maps.team import first_placed, support_targets
from server.world import (
    Ball,
    Command,
    HomeRobot,
    Mode,
    Opponent,
    Plan,
    RobotHealth,
    RobotPlan,
    Role,
    WorldState,
)

__all__ = ["FORMATION", "Planner", "PlannerMemory", "formation_point", "plan_step"]

Point = tuple[float, float]
DOUBTED = (RobotHealth.SUSPECT, RobotHealth.LOCKED, RobotHealth.KICK_INEFFECTIVE)


class PlannerMemory(NamedTuple):
    """What the planner carries from one frame to the next (a NamedTuple: built every frame)."""

    mode: Mode | None = None
    kicker: int | None = None
    watches: Mapping[int, Watch] | None = None
    """The health monitor's watch of every robot (``server.maps.health``)."""
    t_ns: int | None = None
    """The last frame's time."""
    told: Mapping[int, RobotPlan] | None = None
    """What the last plan told each robot (the monitor judges progress against it)."""
    roles: Mapping[int, Role] | None = None
    """The roles reallocation gave last frame."""

    def restarted(self) -> PlannerMemory:
        """The memory after a restart: no mode or kicker, the robots' health and roles kept."""
        return PlannerMemory(None, None, self.watches, None, None, self.roles)


_NO_MEMORY = PlannerMemory()

FieldId = tuple[str, int | None]
"""One working field: its kind and, for the per-robot kinds, the robot (``("kick_to", None)``,
``("attack_goto", 3)``)."""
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
    """One pass of Algorithm 1 over a world snapshot, after the health monitor and (when
    ``params.reallocation`` is on) the reallocation of roles among the robots available.

    ``use_fast`` picks the numba kernels (proven equal to the numpy reference); ``inspect`` also
    returns the working fields it names (every one for True) with their elements, which the hot
    path otherwise skips.
    """
    start_ns = time.perf_counter_ns()
    params = field_params(params, world.field)  # the field's distances (field_scale.py)
    memory = memory or _NO_MEMORY
    if use_fast and world.ball is not None:
        plan, next_memory = (_fast_step or _load_fast_step())(world, params, memory, start_ns)
        if not inspect:
            return tuple.__new__(PlanResult, (plan, next_memory, None))
        reallocated = next_memory.roles if params.reallocation >= 0.5 else None
        planned = world if reallocated is None else _with_roles(world, reallocated)
        return PlanResult(plan, next_memory, inspect_fields(planned, params, memory, inspect))
    watches = monitor(world, memory.watches or {}, memory.t_ns, memory.told or {})
    health = {robot_id: watch.health for robot_id, watch in watches.items()}
    penalties, roles, reallocated = None, memory.roles, None
    if params.reallocation >= 0.5:
        roles = reallocated = assign_roles(
            world.field, world.home, health, memory.roles or {}, params
        )
        doubted = [i for i, h in health.items() if h in DOUBTED and i in roles]
        penalties = dict.fromkeys(doubted, params.kicker_penalty_m) if doubted else None
    planned = world if reallocated is None else _with_roles(world, reallocated)
    robots, kicker, mode, notes = _reference_frame(planned, params, memory, penalties)
    by_id = {r.id: r for r in robots}
    out = []
    for robot in world.home:
        planned_robot = by_id.get(robot.id)
        robot_health = health[robot.id]
        if planned_robot is None:  # failed: left out of every field, sent to its post
            x_m, y_m = _post(world, robot)
            planned_robot = RobotPlan(robot.id, robot.role, Command.GOTO, x_m, y_m, robot_health)
        elif planned_robot.health is not robot_health:  # most frames: every robot ok, no copy
            planned_robot = planned_robot._replace(health=robot_health)
        out.append(planned_robot)
    plan = Plan(mode, kicker, tuple(out), (time.perf_counter_ns() - start_ns) / 1000.0, notes)
    told = {r.id: r for r in out}
    next_memory = PlannerMemory(mode, kicker, watches, world.t_ns, told, roles)
    if inspect:
        planned = world if reallocated is None else _with_roles(world, reallocated)
        return PlanResult(plan, next_memory, inspect_fields(planned, params, memory, inspect))
    return PlanResult(plan, next_memory, None)


FastStep = Callable[[WorldState, Params, PlannerMemory, int], tuple[Plan, PlannerMemory]]
_fast_step: FastStep | None = None
"""``fast_frame.step`` once loaded (an import statement per frame costs a plan's tenth)."""


def _load_fast_step() -> FastStep:
    global _fast_step  # noqa: PLW0603 (loaded once, on first use)
    # Imported here, not at the top: the reference alone never loads numba.
    from server.maps import fast_frame  # noqa: PLC0415

    _fast_step = fast_frame.step
    return _fast_step


def fields_as_planned(
    world: WorldState, params: Params, memory: PlannerMemory | None = None
) -> Inspection:
    """The working fields exactly as ``plan_step`` inspected them for this world and the memory
    going into it (the kicker, the hand-out order and the reallocated roles included), by the
    reference: what a replay or a recorder shows for a tick planned without inspection."""
    fields = plan_step(world, params, memory, use_fast=False, inspect=True).fields
    return Inspection(None, None) if fields is None else fields


def _with_roles(world: WorldState, roles: Mapping[int, Role]) -> WorldState:
    """The world as reallocation plans it: only the robots with a role, each in its role."""
    home = tuple(replace(r, role=roles[r.id]) for r in world.home if r.id in roles)
    return replace(world, home=home)


def _reference_frame(
    world: WorldState,
    params: Params,
    memory: PlannerMemory,
    penalties: Mapping[int, float] | None,
) -> tuple[tuple[RobotPlan, ...], int | None, Mode, tuple[str, ...]]:
    """Algorithm 1 by the numpy reference: every robot's plan, the kicker, the mode, notes."""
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
        robots = _in_order(world, plans)
        return robots, None, memory.mode or Mode.DEFEND, ("ball unseen: formation",)
    ball = (world.ball.x_m, world.ball.y_m)
    kicker, mode = decide(
        ball, field_robots, world.opponents, memory.mode, memory.kicker, params, penalties
    )
    goalie_plan_ = plans[goalie.id] if goalie is not None else None
    plan_kicker = kicker
    if goalie_plan_ is not None and goalie_plan_.command is Command.KICK:
        # One kicker: the goalie clears from its area, so no field robot is sent to the ball.
        kicker, plan_kicker = None, goalie_plan_.id
    if kicker is not None:
        kick = kick_to_field(world, ball, params)
        assert kick.chosen is not None
        plans[kicker] = RobotPlan(
            kicker, _role_of(world, kicker), Command.KICK, *spec.centre_of(*kick.chosen)
        )
    placed = first_placed(ball, goalie_plan_, kicker)
    targets, _ = support_targets(world, ball, params, kicker, mode, placed)
    for robot_id, target in targets.items():
        plans[robot_id] = RobotPlan(robot_id, _role_of(world, robot_id), Command.GOTO, *target)
    return _in_order(world, plans), plan_kicker, mode, ()


def _post(world: WorldState, robot: HomeRobot) -> Point:
    """Where a failed robot is sent: its role's formation point, or, when it stands there
    already, 0.25 m from it towards the centre spot; if it moves there, it is alive."""
    x_m, y_m = formation_point(world.field, robot.role)
    if math.dist((robot.x_m, robot.y_m), (x_m, y_m)) > 0.2:
        return (x_m, y_m)
    norm = math.hypot(robot.x_m, robot.y_m) or 1.0
    return (robot.x_m - 0.25 * robot.x_m / norm, robot.y_m - 0.25 * robot.y_m / norm)


def _role_of(world: WorldState, robot_id: int) -> Role:
    robot = world.robot(robot_id)
    assert robot is not None
    return robot.role


def _in_order(world: WorldState, plans: dict[int, RobotPlan]) -> tuple[RobotPlan, ...]:
    return tuple(plans[robot.id] for robot in world.home if robot.id in plans)


def inspect_fields(
    world: WorldState,
    params: Params,
    memory: PlannerMemory | None = None,
    wanted: Wanted = True,
) -> Inspection:
    """The working fields ``wanted`` names (True: all four for every field robot, attack and
    defence both), by the reference, with the contribution of every element. The kicker and the
    hand-out order are the plan's (from ``memory``, as ``plan_step`` decides them); the kicker's
    own "go to" fields are those it would have with every other robot placed.

    Each field costs tens of microseconds, so only what someone looks at is computed: the team
    fields when asked, and a mode's "go to" fields (handed out in turn, so one robot's needs the
    others' before it) only when one of that kind is asked."""
    params = field_params(params, world.field)  # once: a derived set is kept as it is
    if world.ball is None or not wanted:
        return Inspection(None, None)
    kinds = None if wanted is True or isinstance(wanted, bool) else {kind for kind, _ in wanted}
    memory = memory or _NO_MEMORY
    ball = (world.ball.x_m, world.ball.y_m)
    spec = world.field
    goalie = next((r for r in world.home if r.role is Role.GOALIE), None)
    field_robots = [robot for robot in world.home if robot.role is not Role.GOALIE]
    kicker, _ = decide(ball, field_robots, world.opponents, memory.mode, memory.kicker, params)
    goalie_plan_ = goalie_plan(spec, goalie, world.ball, params) if goalie is not None else None
    if goalie_plan_ is not None and goalie_plan_.command is Command.KICK:
        kicker = None
    placed = first_placed(ball, goalie_plan_, kicker)
    attack: dict[int, WorkingField] = {}
    defend: dict[int, WorkingField] = {}
    for mode, out, kind in (
        (Mode.ATTACK, attack, "attack_goto"),
        (Mode.DEFEND, defend, "defend_goto"),
    ):
        if kinds is not None and kind not in kinds:
            continue
        targets, fields = support_targets(world, ball, params, kicker, mode, placed)
        out.update(fields)
        if kicker is not None:
            kicker_robot = world.robot(kicker)
            assert kicker_robot is not None
            everyone = {**targets, **{k: v for k, v in placed.items() if k != kicker}}
            if mode is Mode.ATTACK:
                out[kicker] = attack_goto_field(world, ball, kicker_robot, params, everyone)
            else:
                out[kicker] = defend_goto_field(world, kicker_robot, params, everyone)
    asked = kinds is None or "action_selection" in kinds

    def _has(fields: dict[int, WorkingField], kind: str, robot_id: int) -> bool:
        return robot_id in fields and (isinstance(wanted, bool) or (kind, robot_id) in wanted)

    return Inspection(
        action_selection=action_selection_field(spec, ball) if asked else None,
        kick_to=kick_to_field(world, ball, params) if kinds is None or "kick_to" in kinds else None,
        attack_goto={r.id: attack[r.id] for r in field_robots if _has(attack, "attack_goto", r.id)},
        defend_goto={r.id: defend[r.id] for r in field_robots if _has(defend, "defend_goto", r.id)},
    )


def warm_up(params: Params = DEFAULT_PARAMS) -> None:
    """Compile (or load from numba's cache) every fast-path kernel by planning a small world in
    attack and in defence, so a match loop's first tick is as fast as the rest."""
    home = (
        HomeRobot(0, -1.2, 0.0, 0.0, Role.GOALIE),
        HomeRobot(1, -0.2, 0.0, 0.0, Role.CENTRE),
        HomeRobot(2, -0.6, 0.3, 0.0, Role.DEFENDER),
    )
    # The centre and the defender standing at each other's points: with reallocation on, the
    # solver gives them each other's roles, and the kernel that plans with given roles compiles.
    swapped = (home[0], replace(home[1], x_m=-0.7, y_m=0.3), replace(home[2], x_m=0.3, y_m=-0.2))
    for team in (home, swapped):
        for opponent_x_m in (0.4, 0.05):  # we control the ball, then they do
            plan_step(WorldState(Ball(0.1, 0.0), team, (Opponent(opponent_x_m, 0.0),)), params)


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
        """After a restart: mode and kicker forgotten, the robots' health and roles kept (a
        dead robot is still dead after a goal)."""
        self.memory = self.memory.restarted()

"""The fast path's frame: the world packed into arrays, one kernel call for the health monitor,
the held-roles check and Algorithm 1 (``server.maps.kernels_frame.frame``), and the plan and the
planner's next memory built from what it returns.

The memory keeps the kernel's arrays (``ArrayWatches``), so the next frame hands them straight
back; a memory from anywhere else (the reference path, a recording) is read into arrays once.
Everything a caller sees is what the reference path gives: ``memory.watches`` is a mapping of
``Watch``, built on demand, and ``memory.told`` and ``memory.roles`` are plain mappings.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Mapping
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from server.field import FieldSpec
from server.maps import elements as el
from server.maps import kernels_frame as kf
from server.maps.fast import frame_static, plan_frame
from server.maps.health import GAP_NS, Watch
from server.maps.params import Params
from server.maps.planner import PlannerMemory
from server.maps.roles import PRIORITY, anchors, assign_roles
from server.world import Command, Mode, Plan, RobotHealth, RobotPlan, Role, WorldState

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]

HEALTH_ORDER = (
    RobotHealth.OK,
    RobotHealth.SUSPECT,
    RobotHealth.LOCKED,
    RobotHealth.FAILED,
    RobotHealth.KICK_INEFFECTIVE,
)
"""The kernel's health codes (``kernels_frame.OK`` ...) in order."""
_HEALTH_CODE = {health: code for code, health in enumerate(HEALTH_ORDER)}
_ROLE_INDEX = {role: i for i, role in enumerate(el.ROLE_ORDER)}
_COMMANDS = (Command.HALT, Command.GOTO, Command.KICK)
_COMMAND_CODE = {command: code for code, command in enumerate(_COMMANDS)}
_MODES = (Mode.ATTACK, Mode.DEFEND)
_GOALIE = el.ROLE_ORDER.index(Role.GOALIE)
_PRIORITY = np.array([PRIORITY.index(role) for role in el.ROLE_ORDER], dtype=np.int64)
_ROLES = el.ROLE_ORDER
_new = tuple.__new__
"""Builds a NamedTuple from a tuple without its keyword-parsing ``__new__`` (a hot loop)."""


@lru_cache(maxsize=16)
def _anchors(spec: FieldSpec) -> F64:
    """Every role's formation point, a row per ``ROLE_ORDER`` index."""
    points = anchors(spec)
    return np.array([points[role] for role in el.ROLE_ORDER], dtype=np.float64)


class ArrayWatches(Mapping[int, Watch]):
    """The monitor's watches as the kernel keeps them (a row per home robot, in ``ids`` order),
    read as a mapping of ``Watch``; with the plan rows and the roles of the same frame, which
    the next frame's kernel takes as they are."""

    __slots__ = ("floats", "held", "ids", "ints", "roles", "rows", "told")

    def __init__(self, ids: tuple[int, ...], ints: I64, floats: F64, rows: F64, roles: I64,
                 told: Mapping[int, RobotPlan], held: Mapping[int, Role]) -> None:  # fmt: skip
        self.ids, self.ints, self.floats, self.rows, self.roles = ids, ints, floats, rows, roles
        self.told, self.held = told, held
        """The memory's ``told`` and ``roles`` built from ``rows`` and ``roles`` (identity tells
        the next frame the arrays are still the memory's)."""

    def __getitem__(self, robot_id: int) -> Watch:
        try:
            i = self.ids.index(robot_id)
        except ValueError:
            raise KeyError(robot_id) from None
        (_, health, anchor_t, kick_since, cooldown) = self.ints[i].tolist()
        (anchor_x, anchor_y, last_x, last_y, kick_best) = self.floats[i].tolist()
        return Watch(HEALTH_ORDER[health], anchor_x, anchor_y, anchor_t, last_x, last_y,
                     kick_since, kick_best, cooldown)  # fmt: skip

    def __iter__(self) -> Iterator[int]:
        return iter(self.ids)

    def __len__(self) -> int:
        return len(self.ids)


def _watch_arrays(ids: tuple[int, ...], watches: Mapping[int, Watch] | None) -> tuple[I64, F64]:
    """A memory's watches (any mapping) as the kernel's arrays, in ``ids`` order."""
    ints = np.zeros((len(ids), kf.WI_COUNT), dtype=np.int64)
    floats = np.zeros((len(ids), kf.WF_COUNT))
    for i, robot_id in enumerate(ids):
        watch = None if watches is None else watches.get(robot_id)
        if watch is not None:
            ints[i] = (1, _HEALTH_CODE[watch.health], watch.anchor_t_ns, watch.kick_since_ns,
                       watch.cooldown_until_ns)  # fmt: skip
            floats[i] = (watch.anchor_x_m, watch.anchor_y_m, watch.last_x_m, watch.last_y_m,
                         watch.kick_best_m)  # fmt: skip
    return ints, floats


def _told_rows(ids: tuple[int, ...], told: Mapping[int, RobotPlan] | None) -> F64:
    rows = np.full((len(ids), 3), -1.0)
    for i, robot_id in enumerate(ids):
        plan = None if told is None else told.get(robot_id)
        if plan is not None:
            rows[i] = (_COMMAND_CODE[plan.command], plan.target_x_m, plan.target_y_m)
    return rows


def _held_over(ints: I64, gap_ns: int) -> I64:
    """``health.held_over`` on the watch arrays (a copy: the memory's arrays are not changed)."""
    out = ints.copy()
    out[:, kf.WI_ANCHOR_T] += gap_ns
    for column in (kf.WI_KICK_SINCE, kf.WI_COOLDOWN):
        out[:, column] = np.where(out[:, column] >= 0, out[:, column] + gap_ns, -1)
    return out


def step(
    world: WorldState, params: Params, memory: PlannerMemory, start_ns: int
) -> tuple[Plan, PlannerMemory]:
    """``planner.plan_step`` for a world with the ball seen, by the kernels (no inspection)."""
    ball = world.ball
    assert ball is not None
    spec = world.field
    xs, ys, base, masks, grid, weights, control = frame_static(spec, params)
    home_robots = world.home
    ids = tuple(r.id for r in home_robots)
    held = memory.roles
    previous = memory.watches
    if (
        isinstance(previous, ArrayWatches)
        and previous.ids == ids
        and (memory.told is previous.told and held is previous.held)
    ):
        ints, floats, told, current = previous.ints, previous.floats, previous.rows, previous.roles
        fast = True
    else:
        fast = False
        ints, floats = _watch_arrays(ids, previous)
        told = _told_rows(ids, memory.told)
        held_roles = held or {}
        current = np.array(
            [_ROLE_INDEX[held_roles.get(r.id, r.role)] for r in home_robots], dtype=np.int64
        )
    # One flat list, one array: home rows then opponent rows (cheaper than one array each).
    flat: list[float] = []
    for r in home_robots:
        flat += (r.x_m, r.y_m, r.age_ns, r.id, _ROLE_INDEX[r.role])
    for o in world.opponents:
        flat += (o.x_m, o.y_m)
    packed = np.array(flat, dtype=np.float64)
    last_t_ns, t_ns = memory.t_ns, world.t_ns
    restart = last_t_ns is None or t_ns < last_t_ns
    if last_t_ns is not None and t_ns - last_t_ns > GAP_NS:
        ints = _held_over(ints, t_ns - last_t_ns)
    reallocation = params.reallocation >= 0.5
    status, ints, floats, roles, rows, kicker, mode = kf.frame(
        xs, ys, grid, base, masks, packed, len(ids), told, ints, floats, current, t_ns, restart,
        ball.x_m, ball.y_m, ball.vx_mps, ball.vy_mps,
        -1 if memory.kicker is None else memory.kicker,
        -1 if memory.mode is None else _MODES.index(memory.mode),
        reallocation, params.kicker_penalty_m, params.role_hysteresis_m, _PRIORITY,
        _anchors(spec), _GOALIE, weights, control,
    )  # fmt: skip
    health_codes = ints[:, kf.WI_HEALTH].tolist()
    if status == kf.NEED_SOLVER:
        roles, rows, kicker, mode = _solved(world, params, memory, health_codes, rows)
    role_list = roles.tolist()
    robots = tuple(
        _new(
            RobotPlan,
            (robot_id, _ROLES[role], _COMMANDS[int(command)], x_m, y_m, HEALTH_ORDER[health]),
        )
        for robot_id, role, (command, x_m, y_m), health in zip(
            ids, role_list, rows.tolist(), health_codes, strict=True
        )
    )
    plan = Plan(
        _MODES[mode],
        None if kicker < 0 else int(kicker),
        robots,
        (time.perf_counter_ns() - start_ns) / 1000.0,
    )
    told_map = dict(zip(ids, robots, strict=True))
    next_roles: Mapping[int, Role] | None = held
    if reallocation and not (
        # The usual frame: last frame's roles, for the same robots, none failed then or now.
        fast and status == 0 and held is not None and len(held) == len(ids)
        and kf.FAILED not in health_codes
    ):  # fmt: skip
        next_roles = {
            r.id: r.role for r, h in zip(robots, health_codes, strict=True) if h != kf.FAILED
        }
    watches = ArrayWatches(ids, ints, floats, rows, roles, told_map, next_roles)  # type: ignore[arg-type]
    return plan, PlannerMemory(plan.mode, plan.kicker, watches, t_ns, told_map, next_roles)


def _solved(world: WorldState, params: Params, memory: PlannerMemory, health_codes: list[int],
            rows: F64) -> tuple[I64, F64, int, int]:  # fmt: skip
    """The frame when the held roles may not be best: the reference's assignment, then
    Algorithm 1 by the kernel with those roles."""
    health = {r.id: HEALTH_ORDER[h] for r, h in zip(world.home, health_codes, strict=True)}
    given = assign_roles(world.field, world.home, health, memory.roles or {}, params)
    doubted = [
        i for i, h in health.items()
        if h in (RobotHealth.SUSPECT, RobotHealth.LOCKED, RobotHealth.KICK_INEFFECTIVE)
        and i in given
    ]  # fmt: skip
    penalties = dict.fromkeys(doubted, params.kicker_penalty_m) if doubted else None
    assert world.ball is not None
    robots, kicker, mode = plan_frame(
        world, world.ball, params, memory.mode, memory.kicker, penalties, given
    )
    by_id = {r.id: r for r in robots}
    rows = rows.copy()
    roles = np.empty(len(world.home), dtype=np.int64)
    for i, robot in enumerate(world.home):
        planned = by_id.get(robot.id)
        roles[i] = _ROLE_INDEX[robot.role if planned is None else planned.role]
        if planned is not None:
            rows[i] = (_COMMAND_CODE[planned.command], planned.target_x_m, planned.target_y_m)
    return roles, rows, -1 if kicker is None else kicker, _MODES.index(mode)

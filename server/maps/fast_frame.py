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
from server.maps.fast import frame_static
from server.maps.health import GAP_NS, Watch
from server.maps.params import Params
from server.maps.planner import PlannerMemory
from server.maps.roles import PRIORITY, anchors, assign_roles
from server.world import Command, HomeRobot, Mode, Plan, RobotHealth, RobotPlan, Role, WorldState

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
_empty, _INT = np.empty, np.int64
assert (kf.WI_HEALTH, kf.WI_ROLE, kf.WI_COMMAND, kf.WF_TARGET_X, kf.WF_TARGET_Y) == (1, 5, 6, 5, 6)


@lru_cache(maxsize=16)
def _anchors_of(spec: FieldSpec) -> F64:
    points = anchors(spec)
    return np.array([points[role] for role in el.ROLE_ORDER], dtype=np.float64)


_last_anchors: list[tuple[FieldSpec, F64]] = []


def _anchors(spec: FieldSpec) -> F64:
    """Every role's formation point, a row per ``ROLE_ORDER`` index; the last field's found by
    identity (hashing a FieldSpec every frame costs more than the look-up)."""
    if _last_anchors and _last_anchors[0][0] is spec:
        return _last_anchors[0][1]
    found = _anchors_of(spec)
    _last_anchors[:] = [(spec, found)]
    return found


class ArrayWatches(Mapping[int, Watch]):
    """The monitor's watches as the kernel keeps them (a row per home robot, in ``ids`` order),
    read as a mapping of ``Watch``; the same rows hold the role each robot holds and what it was
    told this frame, which the next frame's kernel takes as they are."""

    __slots__ = ("floats", "held", "ids", "ints", "told")

    def __init__(
        self,
        ids: tuple[int, ...],
        ints: I64,
        floats: F64,
        told: Mapping[int, RobotPlan],
        held: Mapping[int, Role] | None,
    ) -> None:
        self.ids, self.ints, self.floats = ids, ints, floats
        self.told, self.held = told, held
        """The memory's ``told`` and ``roles`` built from the rows (identity tells the next
        frame the arrays are still the memory's)."""

    def __getitem__(self, robot_id: int) -> Watch:
        try:
            i = self.ids.index(robot_id)
        except ValueError:
            raise KeyError(robot_id) from None
        (_, health, anchor_t, kick_since, cooldown) = self.ints[i, : kf.WI_WATCH].tolist()
        (anchor_x, anchor_y, last_x, last_y, kick_best) = self.floats[i, : kf.WF_WATCH].tolist()
        return Watch(HEALTH_ORDER[health], anchor_x, anchor_y, anchor_t, last_x, last_y,
                     kick_since, kick_best, cooldown)  # fmt: skip

    def __iter__(self) -> Iterator[int]:
        return iter(self.ids)

    def __len__(self) -> int:
        return len(self.ids)


def memory_rows(
    home: tuple[HomeRobot, ...],
    watches: Mapping[int, Watch] | None,
    told: Mapping[int, RobotPlan] | None,
    held: Mapping[int, Role] | None,
) -> tuple[I64, F64]:
    """A memory's watches, told plans and held roles (any mappings) as the kernel's rows, in
    ``home`` order (a robot not held keeps its input role)."""
    ints = np.zeros((len(home), kf.WI_COUNT), dtype=np.int64)
    floats = np.zeros((len(home), kf.WF_COUNT))
    for i, robot in enumerate(home):
        watch = None if watches is None else watches.get(robot.id)
        if watch is not None:
            ints[i, : kf.WI_WATCH] = (1, _HEALTH_CODE[watch.health], watch.anchor_t_ns,
                                      watch.kick_since_ns, watch.cooldown_until_ns)  # fmt: skip
            floats[i, : kf.WF_WATCH] = (watch.anchor_x_m, watch.anchor_y_m, watch.last_x_m,
                                        watch.last_y_m, watch.kick_best_m)  # fmt: skip
        role = robot.role if held is None else held.get(robot.id, robot.role)
        ints[i, kf.WI_ROLE] = _ROLE_INDEX[role]
        plan = None if told is None else told.get(robot.id)
        ints[i, kf.WI_COMMAND] = -1 if plan is None else _COMMAND_CODE[plan.command]
        if plan is not None:
            floats[i, kf.WF_TARGET_X :] = (plan.target_x_m, plan.target_y_m)
        else:
            floats[i, kf.WF_TARGET_X :] = -1.0
    return ints, floats


def step(
    world: WorldState, params: Params, memory: PlannerMemory, start_ns: int
) -> tuple[Plan, PlannerMemory]:
    """``planner.plan_step`` for a world with the ball seen, by the kernels (no inspection)."""
    ball = world.ball
    assert ball is not None
    spec = world.field
    xs, ys, base, masks, grid, weights, control = frame_static(spec, params)
    home_robots = world.home
    # One flat list, one array: home rows then opponent rows (cheaper than one array each).
    flat: list[float] = []
    id_list = []
    for r in home_robots:
        flat += (r.x_m, r.y_m, r.age_ns, r.id, _ROLE_INDEX[r.role])
        id_list.append(r.id)
    for o in world.opponents:
        flat += (o.x_m, o.y_m)
    packed = np.array(flat, dtype=np.float64)
    ids = tuple(id_list)
    held = memory.roles
    previous = memory.watches
    if (
        previous.__class__ is ArrayWatches
        and previous.ids == ids
        and memory.told is previous.told
        and held is previous.held
    ):
        ints, floats = previous.ints, previous.floats
        fast = True
    else:
        fast = False
        ints, floats = memory_rows(home_robots, previous, memory.told, held)
    last_t_ns, t_ns = memory.t_ns, world.t_ns
    restart = last_t_ns is None or t_ns - last_t_ns > GAP_NS or t_ns < last_t_ns
    reallocation = params.reallocation >= 0.5
    previous_kicker = -1 if memory.kicker is None else memory.kicker
    previous_mode = -1 if memory.mode is None else _MODES.index(memory.mode)
    n = len(ids)
    last_ints, last_floats = ints, floats
    ints, floats = _empty((n, kf.WI_COUNT), _INT), _empty((n, kf.WF_COUNT))
    status, kicker, mode, failed = kf.frame(
        xs, ys, grid, base, masks, packed, n, last_ints, last_floats, t_ns, restart,
        ball.x_m, ball.y_m, ball.vx_mps, ball.vy_mps, previous_kicker, previous_mode,
        reallocation, params.kicker_penalty_m, params.role_hysteresis_m, _PRIORITY,
        _anchors(spec), _GOALIE, weights, control, ints, floats,
    )  # fmt: skip
    if status == kf.NEED_SOLVER:
        codes = ints[:, kf.WI_HEALTH].tolist()
        health = {r.id: HEALTH_ORDER[h] for r, h in zip(home_robots, codes, strict=True)}
        given = assign_roles(spec, home_robots, health, held or {}, params, held_checked=True)
        roles = np.array([_ROLE_INDEX[given[i]] if i in given else -1 for i in ids], np.int64)
        kicker, mode = kf.plan_given(
            xs, ys, grid, base, masks, packed, n, ints, floats, roles,
            ball.x_m, ball.y_m, ball.vx_mps, ball.vy_mps, previous_kicker, previous_mode,
            params.kicker_penalty_m, _GOALIE, weights, control,
        )  # fmt: skip
    # The columns by number (asserted below): a module attribute per look-up costs a tenth here.
    robots = tuple(
        [
            _new(RobotPlan,
                 (robot_id, _ROLES[i[5]], _COMMANDS[i[6]], f[5], f[6], HEALTH_ORDER[i[1]]))
            for robot_id, i, f in zip(ids, ints.tolist(), floats.tolist(), strict=True)
        ]
    )  # fmt: skip
    plan = _new(
        Plan,
        (_MODES[mode], None if kicker < 0 else kicker, robots,
         (time.perf_counter_ns() - start_ns) / 1000.0, ()),
    )  # fmt: skip
    told_map = dict(zip(ids, robots, strict=True))
    next_roles: Mapping[int, Role] | None = held
    if reallocation and not (
        # The usual frame: last frame's roles, for the same robots, none failed then or now.
        fast and status == 0 and held is not None and len(held) == len(ids) and failed == 0
    ):
        next_roles = {r.id: r.role for r in robots if r.health is not RobotHealth.FAILED}
    watches = ArrayWatches(ids, ints, floats, told_map, next_roles)
    return plan, _new(PlannerMemory, (plan.mode, plan.kicker, watches, t_ns, told_map, next_roles))

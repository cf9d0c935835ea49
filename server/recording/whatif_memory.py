"""The planner's recorded memory decoded straight into the fast frame's arrays, for what-if.

``records.memory_from_body`` rebuilds every ``Watch`` and hands the fast frame a plain mapping,
which it then packs into arrays again; what-if decodes a memory for every re-planned tick, so
here the tagged JSON goes once into the ``ArrayWatches`` the kernel takes as they are (the same
numbers, so the same plan). A memory of any other shape takes the general decoder.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from server.maps import kernels_frame as kf
from server.maps.fast_frame import _COMMANDS, _ROLE_INDEX, HEALTH_ORDER, ArrayWatches
from server.maps.planner import PlannerMemory
from server.recording import records
from server.world import Command, Mode, RobotHealth, RobotPlan, Role, WorldState

_MEMORY = f"{PlannerMemory.__module__}:{PlannerMemory.__qualname__}"
_WATCH = "server.maps.health:Watch"
_PLAN = f"{RobotPlan.__module__}:{RobotPlan.__qualname__}"
_HEALTH_TAG = f"{RobotHealth.__module__}:{RobotHealth.__qualname__}"
_ROLE_TAG = f"{Role.__module__}:{Role.__qualname__}"
_HEALTH_CODE = {h.value: code for code, h in enumerate(HEALTH_ORDER)}
_HEALTHS = {h.value: h for h in RobotHealth}
_ROLES = {r.value: r for r in Role}
_COMMAND_CODE = {c.value: code for code, c in enumerate(_COMMANDS)}
_COMMAND_OF = {c.value: c for c in Command}
_MODE_OF = {m.value: m for m in Mode}
_new = tuple.__new__


class _ShapeError(Exception):
    """The memory is not the shape this decoder reads (the general one does)."""


def _enum(value: Any, tag: str) -> str:
    if value.__class__ is not dict or value.get("e") != tag:
        raise _ShapeError
    out: str = value["v"]
    return out


def _number(value: Any) -> float:
    if value.__class__ is dict:
        return float(value["f"])  # an infinity, tagged
    return float(value)


def _floats(rows: list[list[Any]], width: int) -> Any:
    try:
        return np.array(rows, dtype=np.float64).reshape(len(rows), width)
    except TypeError:  # another number tagged (not finite): the rare row
        return np.array([[_number(v) for v in row] for row in rows]).reshape(len(rows), width)


def _pairs(value: Any) -> list[Any]:
    if value.__class__ is not dict or "m" not in value:
        raise _ShapeError
    out: list[Any] = value["m"]
    return out


def memory_for(world: WorldState, body: Any) -> PlannerMemory | None:
    """The memory ``body`` records, its watches as the fast frame's arrays for ``world``'s robots
    (equal, as a mapping, to what ``records.memory_from_body`` gives)."""
    if body is None:
        return None
    try:
        return _decoded(world, body)
    except (_ShapeError, KeyError, TypeError, ValueError, IndexError):
        return records.memory_from_body(body)


def _decoded(world: WorldState, body: Any) -> PlannerMemory:
    if body.__class__ is not dict or body.get("t") != _MEMORY:
        raise _ShapeError
    mode_v, kicker, watches_v, t_ns, told_v, roles_v = body["v"]
    if watches_v is None or told_v is None or roles_v is None:
        raise _ShapeError
    mode = None if mode_v is None else _MODE_OF[_enum(mode_v, "server.world:Mode")]
    ids = tuple(r.id for r in world.home)
    index = {robot_id: i for i, robot_id in enumerate(ids)}
    none = [0, 0, 0, 0, 0]
    ints = [none] * len(ids)
    floats: list[list[Any]] = [none] * len(ids)
    told_at: list[list[Any]] = [[-1, -1.0, -1.0]] * len(ids)
    for key, watch in _pairs(watches_v):
        if watch.__class__ is not dict or watch.get("t") != _WATCH:
            raise _ShapeError
        health, ax, ay, at, lx, ly, kick_since, kick_best, cooldown = watch["v"]
        code = _HEALTH_CODE[_enum(health, _HEALTH_TAG)]
        i = index.get(key)
        if i is not None:  # a robot no longer seen: the fast frame reads only the world's
            ints[i] = [1, code, at, kick_since, cooldown]
            if kick_best.__class__ is dict:  # not yet the kicker: an infinity, tagged
                kick_best = _number(kick_best)
            floats[i] = [ax, ay, lx, ly, kick_best]
    told: dict[int, RobotPlan] = {}
    for key, plan in _pairs(told_v):
        if plan.__class__ is not dict or plan.get("t") != _PLAN:
            raise _ShapeError
        rid, role, command, x_m, y_m, health = plan["v"]
        command_v = _enum(command, "server.world:Command")
        told[key] = _new(
            RobotPlan,
            (rid, _ROLES[_enum(role, _ROLE_TAG)], _COMMAND_OF[command_v], _number(x_m),
             _number(y_m), _HEALTHS[_enum(health, _HEALTH_TAG)]),
        )  # fmt: skip
        i = index.get(key)
        if i is not None:
            told_at[i] = [_COMMAND_CODE[command_v], x_m, y_m]
    held = {key: _ROLES[_enum(role, _ROLE_TAG)] for key, role in _pairs(roles_v)}
    # The kernel's rows: the watch, then the role held and the command told (integers), the
    # target told (floats).
    int_rows = [
        [*watch, _ROLE_INDEX[held.get(r.id, r.role)], told_at[i][0]]
        for i, (r, watch) in enumerate(zip(world.home, ints, strict=True))
    ]
    float_rows = [[*watch, *told_at[i][1:]] for i, watch in enumerate(floats)]
    watches = ArrayWatches(
        ids,
        np.array(int_rows, dtype=np.int64).reshape(len(ids), kf.WI_COUNT),
        _floats(float_rows, kf.WF_COUNT),
        told,
        held,
    )
    return PlannerMemory(mode, kicker, watches, t_ns, told, held)

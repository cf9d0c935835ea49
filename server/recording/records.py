"""A tick as recording messages and back, encode and decode side by side (as mcap keeps each
record's write and read together).

Floats are written as JSON numbers, which round-trip exactly (shortest repr), so a replayed
world plans, and its working fields recompute, bit for bit as they did live. The planner's
memory going into each tick is recorded with the plan: with the world and the weights it is all
the planner knew, which is what makes what-if re-planning exact.
"""

from __future__ import annotations

import base64
import importlib
import math
from collections.abc import Mapping
from enum import Enum
from functools import lru_cache
from typing import Any

from server.console.ticks import LoopEvent, RunState, SimStatus, Tick, VisionHealth
from server.console.timings import StageStats
from server.field import FieldSpec
from server.maps.params import Params
from server.maps.planner import PlannerMemory
from server.radio.stats import RadioStats
from server.snapshot import FIELD_KEYS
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

Body = dict[str, Any]


# --- world --------------------------------------------------------------------------------------


def world_body(world: WorldState, digits: int | None = None) -> Body:
    """The world snapshot of DESIGN.md §3 with every value the planner reads (velocities, ages);
    exact, or rounded to ``digits`` decimals for a world nobody plans on."""
    if digits is not None:
        rounded: Body = _rounded(world_body(world), digits)
        return rounded
    ball = world.ball
    return {
        "t_ns": world.t_ns,
        "field": {key: getattr(world.field, key) for key in FIELD_KEYS},
        "ball": None
        if ball is None
        else {
            "x": ball.x_m,
            "y": ball.y_m,
            "vx": ball.vx_mps,
            "vy": ball.vy_mps,
            "age_ns": ball.age_ns,
        },
        "home": [
            {
                "id": r.id,
                "x": r.x_m,
                "y": r.y_m,
                "theta": r.theta_rad,
                "role": r.role.value,
                "vx": r.vx_mps,
                "vy": r.vy_mps,
                "age_ns": r.age_ns,
            }
            for r in world.home
        ],
        "opponents": [
            {"x": o.x_m, "y": o.y_m, "vx": o.vx_mps, "vy": o.vy_mps, "age_ns": o.age_ns}
            for o in world.opponents
        ],
    }


def _rounded(value: Any, digits: int) -> Any:
    if isinstance(value, float):
        return round(value, digits)
    if isinstance(value, dict):
        return {k: _rounded(v, digits) for k, v in value.items()}
    if isinstance(value, list):
        return [_rounded(v, digits) for v in value]
    return value


_ROLES = {role.value: role for role in Role}
_COMMANDS = {command.value: command for command in Command}
_MODES = {mode.value: mode for mode in Mode}


@lru_cache(maxsize=16)
def _field_spec(items: tuple[tuple[str, Any], ...]) -> FieldSpec:
    # A match has one field: built and checked once, not once per tick.
    return FieldSpec(**dict(items))


def world_from_body(body: Body) -> WorldState:
    ball = body["ball"]
    return WorldState(
        ball=None
        if ball is None
        else Ball(
            ball["x"], ball["y"], ball.get("vx", 0.0), ball.get("vy", 0.0), ball.get("age_ns", 0)
        ),
        home=tuple(
            HomeRobot(
                r["id"],
                r["x"],
                r["y"],
                r.get("theta", 0.0),
                _ROLES[r["role"]],
                r.get("vx", 0.0),
                r.get("vy", 0.0),
                r.get("age_ns", 0),
            )
            for r in body["home"]
        ),
        opponents=tuple(
            Opponent(o["x"], o["y"], o.get("vx", 0.0), o.get("vy", 0.0), o.get("age_ns", 0))
            for o in body["opponents"]
        ),
        field=_field_spec(tuple(body["field"].items())),
        t_ns=body.get("t_ns", 0),
    )


# --- plan and the planner's memory ------------------------------------------------------------


def memory_body(memory: PlannerMemory | None) -> Any:
    """The planner's memory, whatever it holds, as tagged JSON (``memory_from_body`` inverts it).

    The memory is made of NamedTuples, enums, mappings and numbers of the planner's own
    modules; each is tagged with its type so it comes back as the same value, infinities too.
    """
    return None if memory is None else _tagged(memory)


def memory_from_body(body: Any) -> PlannerMemory | None:
    if body is None:
        return None
    try:
        memory = _untagged(body)
    except (KeyError, TypeError, AttributeError) as error:
        raise ValueError(f"an untagged object in the planner's memory ({error!r})"[:160]) from None
    if not isinstance(memory, PlannerMemory):
        raise ValueError(f"not a planner memory: {type(memory).__name__}")
    return memory


def _tagged(value: Any) -> Any:
    if isinstance(value, Enum):  # first: a StrEnum or IntEnum is a str or an int too
        return {"e": _type_name(type(value)), "v": value.value}
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else {"f": repr(value)}
    if isinstance(value, tuple) and hasattr(value, "_fields"):
        return {"t": _type_name(type(value)), "v": [_tagged(v) for v in value]}
    if isinstance(value, tuple | list):
        return {"l": [_tagged(v) for v in value]}
    if isinstance(value, Mapping):
        return {"m": [[_tagged(k), _tagged(v)] for k, v in value.items()]}
    raise TypeError(f"the planner's memory holds a {type(value).__name__}, which is not recorded")


def _untagged(value: Any) -> Any:
    # What-if decodes a memory per re-planned tick: a few dict look-ups per value, the enums'
    # members by value from a table (an enum's call costs more than the rest of the decoding).
    if value.__class__ is not dict:
        return value
    name = value.get("e")
    if name is not None:
        return _members(name)[value["v"]]
    name = value.get("t")
    if name is not None:
        return _server_type(name, tuple)._make([_untagged(v) for v in value["v"]])
    pairs = value.get("m")
    if pairs is not None:
        return {_untagged(k): _untagged(v) for k, v in pairs}
    if "f" in value:
        return float(value["f"])
    return tuple([_untagged(v) for v in value["l"]])


@lru_cache(maxsize=64)
def _members(name: str) -> dict[Any, Enum]:
    cls: type[Enum] = _server_type(name, Enum)
    return {member.value: member for member in cls}


def _type_name(cls: type) -> str:
    return f"{cls.__module__}:{cls.__qualname__}"


@lru_cache(maxsize=64)
def _server_type(name: str, base: type) -> Any:
    """A NamedTuple or enum class of this console's own modules (nothing else is built)."""
    module_name, _, qualname = name.partition(":")
    if not module_name.startswith("server."):
        raise ValueError(f"{name}: not one of the console's types")
    cls = getattr(importlib.import_module(module_name), qualname, None)
    if not isinstance(cls, type) or not issubclass(cls, base):
        raise ValueError(f"{name}: not a recorded type")
    return cls


def plan_body(plan: Plan) -> Body:
    """The Plan object of DESIGN.md §3, targets unrounded."""
    out: Body = {
        "mode": plan.mode.value,
        "kicker": plan.kicker,
        "robots": [
            {
                "id": r.id,
                "role": r.role.value,
                "command": r.command.value,
                "target": {"x": r.target_x_m, "y": r.target_y_m},
                "health": r.health.value,
            }
            for r in plan.robots
        ],
        "elapsed_us": plan.elapsed_us,
    }
    if plan.notes:
        out["notes"] = list(plan.notes)
    return out


def plan_from_body(body: Body) -> Plan:
    return Plan(
        _MODES[body["mode"]],
        body["kicker"],
        tuple(
            RobotPlan(
                r["id"],
                _ROLES[r["role"]],
                _COMMANDS[r["command"]],
                r["target"]["x"],
                r["target"]["y"],
                RobotHealth(r.get("health", RobotHealth.OK.value)),
            )
            for r in body["robots"]
        ),
        body.get("elapsed_us", 0.0),
        tuple(body.get("notes", ())),
    )


# --- the rest of a tick: state, health, timings ---------------------------------------------


def _sim_body(sim: SimStatus) -> Body:
    return {
        "paused": sim.paused,
        "speed": sim.speed,
        "opponents": sim.opponents,
        "failed": list(sim.failed),
        "clock_s": sim.clock_s,
        "goals_for": sim.goals_for,
        "goals_against": sim.goals_against,
        "holding": sim.holding,
        "locked_robots": sim.locked_robots,
    }


def status_body(tick: Tick, params_rev: int) -> Body:
    """What the live frame shows beside world and plan (``/tick``)."""
    out: Body = {
        "seq": tick.seq,
        "t_ns": tick.t_ns,
        "state": tick.state.value,
        "sent": tick.sent,
        "planned": tick.plan is not None,
        "coordination": tick.coordination,
        "loop_hz": tick.loop_hz,
        "timings": {k: [v.last_us, v.p50_us, v.p99_us] for k, v in tick.timings.items()},
        "vision": {
            "status": tick.vision.status,
            "error": tick.vision.error,
            "detect_us": tick.vision.detect_us,
            "home_seen": tick.vision.home_seen,
            "ball_seen": tick.vision.ball_seen,
            "stale": tick.vision.stale,
            "fresh_frames": tick.vision.fresh_frames,
            "frame_errors": tick.vision.frame_errors,
            "source_ended": tick.vision.source_ended,
        },
        "radio": tick.radio.as_dict(),
        "params_rev": params_rev,
    }
    if tick.sim is not None:
        out["sim"] = _sim_body(tick.sim)
    return out


def event_body(event: LoopEvent, seq: int | None = None) -> Body:
    out = event.as_dict()
    if seq is not None:
        out["seq"] = seq
    return out


def event_from_body(body: Body) -> LoopEvent:
    return LoopEvent(int(body["t_ns"]), str(body["kind"]), str(body.get("detail", "")))


def radio_body(data: bytes) -> Body:
    return {"data": base64.b64encode(data).decode(), "n_bytes": len(data)}


def params_from_body(body: Body) -> Params:
    return Params().updated(body["params"])


def tick_from_bodies(
    status: Body,
    world: Body,
    plan: Body | None,
    params: Params,
    events: tuple[LoopEvent, ...] = (),
    radio_tx: bytes = b"",
) -> Tick:
    """The Tick the loop published, rebuilt from its messages (fields are recomputed on demand)."""
    sim_body = status.get("sim")
    world_state = world_from_body(world["world"])
    sim = None
    if sim_body is not None:
        truth = world.get("truth")
        sim = SimStatus(
            paused=sim_body["paused"],
            speed=sim_body["speed"],
            opponents=sim_body["opponents"],
            failed=tuple(sim_body["failed"]),
            clock_s=sim_body["clock_s"],
            goals_for=sim_body["goals_for"],
            goals_against=sim_body["goals_against"],
            holding=sim_body["holding"],
            truth=world_state if truth is None else world_from_body(truth),
            locked_robots=sim_body.get("locked_robots", 0),
        )
    return Tick(
        seq=status["seq"],
        t_ns=status["t_ns"],
        world=world_state,
        plan=None if plan is None else plan_from_body(plan["plan"]),
        sent=status["sent"],
        state=RunState(status["state"]),
        coordination=status["coordination"],
        vision=VisionHealth(**status["vision"]),
        timings={k: StageStats(*v) for k, v in status["timings"].items()},
        loop_hz=status["loop_hz"],
        radio=RadioStats(**status["radio"]),
        params=params,
        sim=sim,
        events=events,
        radio_tx=radio_tx,
        memory=None if plan is None else memory_from_body(plan.get("memory")),
    )


def base64_bytes(text: str) -> bytes:
    return base64.b64decode(text)

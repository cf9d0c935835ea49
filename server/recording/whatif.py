"""What-if: re-plan recorded worlds with other weights and say which decisions change.

Each recorded tick is planned again from what the planner knew then (the world, the weights in
force, and its memory going into the tick) with the overrides on top, by the fast path the loop
itself uses (proven equal to the reference), so with no overrides nothing changes, exactly. A
robot's decision is its command and its target; any difference counts as a change.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from server.maps.params import Params
from server.maps.planner import plan_step
from server.recording import records
from server.recording.chunks import TickRecord
from server.recording.reader import PlanRecord
from server.snapshot import plan_to_dict
from server.world import Plan

FRAMES_KEPT = 500
"""A range reports every changed frame up to this many (the counts cover them all)."""


Decision = tuple[str, float, float]


def _recorded_decisions(plan: dict[str, Any]) -> dict[int, Decision]:
    """Each robot's recorded command and target, read from the plan's JSON (no Plan built)."""
    return {r["id"]: (r["command"], r["target"]["x"], r["target"]["y"]) for r in plan["robots"]}


def changed_robots(recorded: dict[int, Decision], replanned: Plan) -> list[int]:
    """Robots whose command or target differs (a robot only in one plan counts as changed)."""
    after: dict[int, Decision] = {
        r.id: (r.command.value, r.target_x_m, r.target_y_m) for r in replanned.robots
    }
    if after == recorded:  # nearly every tick with the recorded weights
        return []
    return sorted(
        rid for rid in recorded.keys() | after.keys() if recorded.get(rid) != after.get(rid)
    )


@dataclass
class WhatIf:
    frames: list[dict[str, Any]] = field(default_factory=list)
    planned: int = 0
    changed: int = 0
    per_robot_planned: dict[int, int] = field(default_factory=dict)
    per_robot_changed: dict[int, int] = field(default_factory=dict)
    truncated: bool = False

    def as_dict(self) -> dict[str, Any]:
        return {
            "frames": self.frames,
            "frames_planned": self.planned,
            "frames_changed": self.changed,
            "changed_fraction": self.changed / self.planned if self.planned else 0.0,
            "per_robot": {
                str(rid): {
                    "planned": n,
                    "changed": self.per_robot_changed.get(rid, 0),
                    "changed_fraction": self.per_robot_changed.get(rid, 0) / n,
                }
                for rid, n in sorted(self.per_robot_planned.items())
            },
            "truncated": self.truncated,
        }


def planned(rec: TickRecord) -> PlanRecord | None:
    """A replayed tick as what-if reads it (None when nothing was planned)."""
    if rec.plan is None or rec.world is None:
        return None
    return PlanRecord(rec.seq, rec.t_ns, rec.world, rec.plan)


def replan(
    ticks: Iterable[PlanRecord],
    params_at: Any,
    overrides: dict[str, float],
    *,
    keep_all: bool = False,
) -> WhatIf:
    """Re-plan every tick that MAPS planned; ``params_at(rev)`` gives the weights of a revision.

    ``keep_all`` keeps every frame in the answer (a single moment), otherwise only changed ones.
    """
    out = WhatIf()
    weights: dict[int, Params] = {}
    per_robot_planned = out.per_robot_planned
    for rec in ticks:
        if not rec.plan.get("coordination", True):
            continue  # the control arm planned this tick, not MAPS
        rev = int(rec.plan.get("params_rev", 0))
        params = weights.get(rev)
        if params is None:
            params = weights[rev] = params_at(rev).updated(overrides)
        world = records.world_from_body(rec.world["world"])
        recorded = _recorded_decisions(rec.plan["plan"])
        memory = records.memory_from_body(rec.plan.get("memory"))
        replanned = plan_step(world, params, memory).plan
        changed = changed_robots(recorded, replanned)
        out.planned += 1
        for rid in recorded:
            per_robot_planned[rid] = per_robot_planned.get(rid, 0) + 1
        if changed:
            out.changed += 1
            for rid in changed:
                out.per_robot_changed[rid] = out.per_robot_changed.get(rid, 0) + 1
        if keep_all or changed:
            if len(out.frames) < FRAMES_KEPT:
                out.frames.append(
                    {
                        "t_ns": rec.t_ns,
                        "seq": rec.seq,
                        "recorded": plan_to_dict(records.plan_from_body(rec.plan["plan"])),
                        "replanned": plan_to_dict(replanned),
                        "changed": bool(changed),
                        "changed_robots": changed,
                    }
                )
            else:
                out.truncated = True
    return out


def merged(parts: Iterable[WhatIf]) -> WhatIf:
    """The answers of consecutive slices of a range as one (frames in order, at most
    ``FRAMES_KEPT``; counts added up)."""
    out = WhatIf()
    for part in parts:
        room = FRAMES_KEPT - len(out.frames)
        out.frames.extend(part.frames[:room])
        out.truncated = out.truncated or part.truncated or len(part.frames) > room
        out.planned += part.planned
        out.changed += part.changed
        for rid, n in part.per_robot_planned.items():
            out.per_robot_planned[rid] = out.per_robot_planned.get(rid, 0) + n
        for rid, n in part.per_robot_changed.items():
            out.per_robot_changed[rid] = out.per_robot_changed.get(rid, 0) + n
    return out


def _decisions(plan: Plan) -> dict[int, Decision]:
    return {r.id: (r.command.value, r.target_x_m, r.target_y_m) for r in plan.robots}


def compare(
    ticks: Iterable[PlanRecord], params_at: Any, a: dict[str, float], b: dict[str, float]
) -> dict[str, Any]:
    """An A/B of two weight sets over a recording: every tick MAPS planned re-planned with ``a``
    and with ``b`` (each on top of the weights in force), how often their decisions differ
    (overall, by robot, and the frames where they do), and how often each departs from what was
    recorded."""
    weights: dict[tuple[int, str], Params] = {}
    planned = differ_frames = 0
    departs = {"a": 0, "b": 0}
    per_robot: dict[int, list[int]] = {}
    frames: list[dict[str, Any]] = []
    truncated = False
    for rec in ticks:
        if not rec.plan.get("coordination", True):
            continue  # the control arm planned this tick, not MAPS
        rev = int(rec.plan.get("params_rev", 0))
        world = records.world_from_body(rec.world["world"])
        recorded = _recorded_decisions(rec.plan["plan"])
        plans: dict[str, Plan] = {}
        for side, overrides in (("a", a), ("b", b)):
            params = weights.get((rev, side))
            if params is None:
                params = weights[rev, side] = params_at(rev).updated(overrides)
            memory = records.memory_from_body(rec.plan.get("memory"))
            plans[side] = plan_step(world, params, memory).plan
            departs[side] += bool(changed_robots(recorded, plans[side]))
        differ = changed_robots(_decisions(plans["a"]), plans["b"])
        planned += 1
        differ_frames += bool(differ)
        for rid in recorded:
            per_robot.setdefault(rid, [0, 0])[0] += 1
        for rid in differ:
            per_robot.setdefault(rid, [0, 0])[1] += 1
        if differ:
            if len(frames) < FRAMES_KEPT:
                frames.append(
                    {
                        "t_ns": rec.t_ns,
                        "seq": rec.seq,
                        "a": plan_to_dict(plans["a"]),
                        "b": plan_to_dict(plans["b"]),
                        "differ_robots": differ,
                    }
                )
            else:
                truncated = True
    return {
        "frames_planned": planned,
        "frames_differ": differ_frames,
        "differ_fraction": differ_frames / planned if planned else 0.0,
        "a_departs_fraction": departs["a"] / planned if planned else 0.0,
        "b_departs_fraction": departs["b"] / planned if planned else 0.0,
        "per_robot": {
            str(rid): {"planned": n, "differ": d, "differ_fraction": d / n if n else 0.0}
            for rid, (n, d) in sorted(per_robot.items())
        },
        "frames": frames,
        "truncated": truncated,
    }

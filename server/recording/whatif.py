"""What-if: re-plan recorded worlds with other weights and say which decisions change.

Each recorded tick is planned again from what the planner knew then (the world, the weights in
force, and its memory going into the tick) with the overrides on top, by the fast path the loop
itself uses (proven equal to the reference), so with no overrides nothing changes, exactly. A
robot's decision is its command and its target; any difference counts as a change.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

from server.maps.params import Params
from server.maps.planner import plan_step
from server.recording import records
from server.recording.reader import PlanRecord, TickRecord
from server.snapshot import plan_to_dict
from server.world import Plan

FRAMES_KEPT = 500
"""A range reports every changed frame up to this many (the counts cover them all)."""


def changed_robots(recorded: Plan, replanned: Plan) -> list[int]:
    """Robots whose command or target differs (a robot only in one plan counts as changed)."""
    before = {r.id: r for r in recorded.robots}
    after = {r.id: r for r in replanned.robots}
    out = []
    for rid in sorted(before.keys() | after.keys()):
        a, b = before.get(rid), after.get(rid)
        decided = None if a is None else (a.command, a.target_x_m, a.target_y_m)
        redecided = None if b is None else (b.command, b.target_x_m, b.target_y_m)
        if decided is None or decided != redecided:
            out.append(rid)
    return out


@dataclass
class WhatIf:
    frames: list[dict[str, Any]] = field(default_factory=list)
    planned: int = 0
    changed: int = 0
    per_robot_planned: dict[int, int] = field(default_factory=dict)
    per_robot_changed: dict[int, int] = field(default_factory=dict)
    truncated: bool = False

    def count(self, recorded: Plan, changed: list[int]) -> None:
        self.planned += 1
        for robot in recorded.robots:
            self.per_robot_planned[robot.id] = self.per_robot_planned.get(robot.id, 0) + 1
        for rid in changed:
            self.per_robot_changed[rid] = self.per_robot_changed.get(rid, 0) + 1
        if changed:
            self.changed += 1

    def keep(self, frame: dict[str, Any]) -> None:
        if len(self.frames) < FRAMES_KEPT:
            self.frames.append(frame)
        else:
            self.truncated = True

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


def _replanned(
    ticks: Iterable[PlanRecord], params_at: Any, overrides: Sequence[dict[str, float]]
) -> Iterator[tuple[PlanRecord, Plan, list[Plan]]]:
    """Each tick MAPS planned: the recorded plan and its re-plan under each set of overrides
    (on top of the weights in force at that tick), from what the planner knew then."""
    weights: dict[tuple[int, int], Params] = {}
    for rec in ticks:
        if not rec.plan.get("coordination", True):
            continue  # the control arm planned this tick, not MAPS
        rev = int(rec.plan.get("params_rev", 0))
        world = records.world_from_body(rec.world["world"])
        recorded = records.plan_from_body(rec.plan["plan"])
        replans = []
        for i, override in enumerate(overrides):
            params = weights.get((rev, i))
            if params is None:
                params = weights[rev, i] = params_at(rev).updated(override)
            memory = records.memory_from_body(rec.plan.get("memory"))
            replans.append(plan_step(world, params, memory).plan)
        yield rec, recorded, replans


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
    for rec, recorded, (replanned,) in _replanned(ticks, params_at, [overrides]):
        changed = changed_robots(recorded, replanned)
        out.count(recorded, changed)
        if keep_all or changed:
            out.keep(
                {
                    "t_ns": rec.t_ns,
                    "seq": rec.seq,
                    "recorded": plan_to_dict(recorded),
                    "replanned": plan_to_dict(replanned),
                    "changed": bool(changed),
                    "changed_robots": changed,
                }
            )
    return out


def compare(
    ticks: Iterable[PlanRecord], params_at: Any, a: dict[str, float], b: dict[str, float]
) -> dict[str, Any]:
    """An A/B of two weight sets over a recording: every tick re-planned with ``a`` and with
    ``b`` (each on top of the weights in force), how often their decisions differ (overall and
    by robot, the frames where they do), and how often each departs from what was recorded."""
    between = WhatIf()
    departs = [0, 0]
    for rec, recorded, (plan_a, plan_b) in _replanned(ticks, params_at, [a, b]):
        differ = changed_robots(plan_a, plan_b)
        between.count(recorded, differ)
        departs[0] += bool(changed_robots(recorded, plan_a))
        departs[1] += bool(changed_robots(recorded, plan_b))
        if differ:
            between.keep(
                {
                    "t_ns": rec.t_ns,
                    "seq": rec.seq,
                    "a": plan_to_dict(plan_a),
                    "b": plan_to_dict(plan_b),
                    "differ_robots": differ,
                }
            )
    counts = between.as_dict()
    planned = between.planned
    return {
        "frames_planned": planned,
        "frames_differ": between.changed,
        "differ_fraction": counts["changed_fraction"],
        "a_departs_fraction": departs[0] / planned if planned else 0.0,
        "b_departs_fraction": departs[1] / planned if planned else 0.0,
        "per_robot": {
            rid: {
                "planned": r["planned"],
                "differ": r["changed"],
                "differ_fraction": r["changed_fraction"],
            }
            for rid, r in counts["per_robot"].items()
        },
        "frames": between.frames,
        "truncated": between.truncated,
    }

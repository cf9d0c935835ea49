"""What the replay plots show, tick by tick: ball speed, possession, per-stage latency and the
radio's rate, from the recorded ticks (a CSV of a range is the same rows)."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable
from typing import Any

from server.console.timings import STAGES
from server.recording.chunks import TickRecord

CONTROL_RADIUS_M = 0.15
"""A robot this close to the ball, and closer than any opponent, has it."""
COLUMNS = (
    "t_ns",
    "seq",
    "ball_speed_mps",
    "possession",
    *(f"{stage}_us" for stage in STAGES),
    "radio_frames_per_s",
)


def _possession(world: dict[str, Any]) -> str:
    ball = world.get("ball")
    if ball is None:
        return "unseen"
    bx, by = ball["x"], ball["y"]
    ours = min((math.hypot(r["x"] - bx, r["y"] - by) for r in world["home"]), default=math.inf)
    theirs = min(
        (math.hypot(o["x"] - bx, o["y"] - by) for o in world["opponents"]), default=math.inf
    )
    if ours <= CONTROL_RADIUS_M and ours < theirs:
        return "home"
    if theirs <= CONTROL_RADIUS_M and theirs < ours:
        return "away"
    return "loose"


def row(rec: TickRecord) -> list[Any]:
    assert rec.status is not None
    assert rec.world is not None
    world = rec.world["world"]
    ball = world.get("ball")
    speed = None if ball is None else round(math.hypot(ball.get("vx", 0.0), ball.get("vy", 0.0)), 4)
    timings = rec.status["timings"]
    latency = [round(timings[s][0], 1) if s in timings else None for s in STAGES]
    radio = round(rec.status["radio"]["frames_per_s"], 2)
    return [rec.t_ns, rec.seq, speed, _possession(world), *latency, radio]


def rows(ticks: Iterable[TickRecord], every: int = 1) -> list[list[Any]]:
    return [row(rec) for i, rec in enumerate(ticks) if i % every == 0]


def as_csv(table: list[list[Any]]) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(COLUMNS)
    writer.writerows(["" if v is None else v for v in r] for r in table)
    return out.getvalue()

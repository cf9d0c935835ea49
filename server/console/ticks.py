"""What the match loop produces and who consumes it: the per-tick value every client and the
recorder see, its parts, and the small interfaces of the publisher and the recorder."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any, Protocol

from server.console.timings import StageStats
from server.maps.params import Params
from server.maps.planner import Inspection, PlannerMemory, Wanted
from server.radio.stats import RadioStats
from server.world import Plan, WorldState


@dataclass(frozen=True, slots=True)
class ParamChange:
    """One applied parameter change, for the dashboard's change log."""

    rev: int
    t_ns: int
    by: str
    changes: dict[str, tuple[float, float]]
    """name -> (old, new)"""


class RunState(StrEnum):
    RUNNING = "running"
    PAUSED = "paused"
    """Simulator frozen (or, on hardware, the robots held); ``start`` resumes."""
    HALTED = "halted"
    """The operator stopped every robot; the world goes on; ``start`` resumes."""


@dataclass(frozen=True, slots=True)
class VisionHealth:
    status: str
    error: str | None
    detect_us: float
    home_seen: int
    ball_seen: bool
    stale: bool
    fresh_frames: int
    """Fresh frames since vision went stale (the robots move again at ``fresh_to_resume``)."""
    frame_errors: int
    source_ended: bool

    def as_dict(self) -> dict[str, Any]:
        return {
            "status": self.status,
            "error": self.error,
            "detect_us": round(self.detect_us, 1),
            "home_seen": self.home_seen,
            "ball_seen": self.ball_seen,
            "stale": self.stale,
            "fresh_frames": self.fresh_frames,
            "frame_errors": self.frame_errors,
            "source_ended": self.source_ended,
        }


@dataclass(frozen=True, slots=True)
class SimStatus:
    paused: bool
    speed: float
    opponents: str
    failed: tuple[int, ...]
    clock_s: float
    goals_for: int
    goals_against: int
    holding: bool
    truth: WorldState
    locked_robots: int = 0
    """Locks so far (server.sim.metrics: pushing against something, still, for 2 s)."""


@dataclass(frozen=True, slots=True)
class LoopEvent:
    t_ns: int
    kind: str
    detail: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {"t_ns": self.t_ns, "kind": self.kind, "detail": self.detail}


@dataclass(frozen=True, slots=True)
class Tick:
    """What one tick produced: the live frame every client and the recorder see."""

    seq: int
    t_ns: int
    world: WorldState
    plan: Plan | None
    sent: bool
    """Whether this tick's plan went to the radio (False while halted, paused or stale)."""
    state: RunState
    coordination: bool
    vision: VisionHealth
    timings: dict[str, StageStats]
    loop_hz: float
    radio: RadioStats
    params: Params
    sim: SimStatus | None = None
    fields: Inspection | None = None
    events: tuple[LoopEvent, ...] = ()
    """Events of this tick only."""
    radio_tx: bytes = b""
    """The bytes that went on the (simulated) air this tick, when the link shows them."""
    memory: PlannerMemory | None = None
    """The planner's memory going into this tick's plan (recorded, so a replay re-plans exactly)."""


class Publisher(Protocol):
    def publish(self, tick: Tick) -> None: ...
    def wanted_fields(self) -> Wanted: ...


class TickRecorder(Protocol):
    """The recorder as the loop sees it: it never blocks, and never raises into the loop."""

    def record_tick(self, tick: Tick) -> None: ...
    def record_params(
        self, t_ns: int, params: Params, changes: dict[str, float], by: str
    ) -> None: ...
    def take_alarms(self) -> list[LoopEvent]:
        """Alarms raised since the last call (a full disk, a lost folder), for the tick's events."""
        ...

"""Every REST and WebSocket message of the console (DESIGN.md §4), in one module.

The parameter models are built from the planner's one schema (``server.maps.params``): names,
bounds, units and help come from there, never written a second time. Inputs are strict: ``false``
is not a number, ``"1"`` is not a number, NaN is not a number, and unknown names are refused.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, create_model

from server.maps.params import PARAM_SPECS
from server.sim.live import MAX_SPEED
from server.sim.opponents import LAYOUTS

_STRICT = ConfigDict(extra="forbid", strict=True)


class RecorderHealth(BaseModel):
    status: Literal["recording", "failed", "closed"]
    path: str | None
    written: int
    dropped: int
    alarm: str | None
    """Why the recording stopped (a full disk, a read-only or lost folder); the match goes on."""


class Health(BaseModel):
    status: Literal["ok", "degraded"]
    """``degraded``: vision is stale, the radio link is down, the loop has stopped, or an alarm
    is raised (see ``alarms``)."""
    version: str
    source: str
    radio: str
    state: str
    loop_hz: float
    ticks: int
    vision_stale: bool
    radio_link_up: bool
    loop_alive: bool
    loop_errors: int
    recording: str | None
    recorder: RecorderHealth | None = None
    alarms: list[str] = []
    """What needs the operator's attention, one line each (the recorder's alarm)."""
    mode: Literal["live", "review"] = "live"
    """``review``: ``maps-console replay``, recordings only (no loop, no radio)."""
    uptime_s: float
    stream_clients: int
    stream_lagging: int
    """Clients more than 2 frames behind: slow readers, getting fewer frames (never a queue)."""


class StageTiming(BaseModel):
    last_us: float
    p50_us: float
    p99_us: float


class Event(BaseModel):
    t_ns: int
    kind: str
    detail: str


class SimState(BaseModel):
    paused: bool
    speed: float
    opponents: str
    failed: list[int]
    clock_s: float
    goals_for: int
    goals_against: int
    holding: bool
    truth: dict[str, Any]


class State(BaseModel):
    """The latest loop tick: what vision saw, what MAPS planned, how long each stage took."""

    seq: int
    t_ns: int
    state: str
    coordination: bool
    sent: bool
    world: dict[str, Any]
    plan: dict[str, Any] | None
    timings: dict[str, StageTiming]
    loop_hz: float
    radio: dict[str, Any]
    vision: dict[str, Any]
    sim: SimState | None
    events: list[Event]
    """The most recent events (up to 20)."""


class ParamSpecOut(BaseModel):
    name: str
    group: str
    value: float
    default: float
    min: float
    max: float
    step: float
    unit: str
    help: str


class ParamsOut(BaseModel):
    params: list[ParamSpecOut]


def _params_update_model() -> type[BaseModel]:
    fields: dict[str, Any] = {
        spec.name: (
            float,
            Field(
                spec.default,
                ge=spec.min,
                le=spec.max,
                allow_inf_nan=False,
                description=f"{spec.help} [{spec.unit or 'no unit'}; group {spec.group}]",
            ),
        )
        for spec in PARAM_SPECS
    }
    model: type[BaseModel] = create_model(
        "ParamsUpdate",
        __config__=_STRICT,
        __doc__="A partial update {name: value}; all or nothing, applied on the next tick.",
        **fields,
    )
    return model


ParamsUpdate = _params_update_model()


class ControlOut(BaseModel):
    state: str
    coordination: bool
    sim: SimState | None


class ResetIn(BaseModel):
    model_config = _STRICT
    seed: int | None = Field(None, ge=0, le=2**32 - 1, description="None: the same seed again")


class MatchSettingsIn(BaseModel):
    """Simulator match settings; give any of them. Speed and opponents need the simulator."""

    model_config = _STRICT
    speed: float | None = Field(None, gt=0, le=MAX_SPEED, allow_inf_nan=False)
    coordination: bool | None = None
    opponents: Literal[LAYOUTS] | None = None  # type: ignore[valid-type]


class FailureIn(BaseModel):
    model_config = _STRICT
    failed: bool = Field(description="true: the robot stops obeying and stands still")


class Recording(BaseModel):
    name: str
    bytes: int
    complete: bool
    """False for a ``.part`` file: being written, or left by a crash."""


class Recordings(BaseModel):
    recording: bool
    current: str | None
    files: list[Recording]


class Hello(BaseModel):
    """The first WebSocket message (text): what the frames that follow describe."""

    type: Literal["hello"] = "hello"
    protocol: int
    field: dict[str, Any]
    params: list[ParamSpecOut]
    fields: dict[str, Any]
    """The working fields a client may subscribe to, and their elements."""
    frame_format: str


class Subscribe(BaseModel):
    """Client to server (text): replace this client's working-field subscriptions."""

    type: Literal["subscribe"]
    fields: list[str]


# --- recordings and replay (DESIGN.md §4) -------------------------------------------------------


class Score(BaseModel):
    model_config = ConfigDict(populate_by_name=True)
    goals_for: int = Field(serialization_alias="for")
    goals_against: int = Field(serialization_alias="against")


class RecordingOut(BaseModel):
    name: str
    start_ns: int | None
    end_ns: int | None
    duration_s: float
    size_bytes: int
    finished: bool
    status: Literal["finished", "recovered", "unfinished", "damaged"]
    """``unfinished``: a ``.part`` being written or left by a crash (``recordings recover``);
    ``damaged``: not readable as a recording (``reason`` says why)."""
    reason: str | None
    started_utc: str | None
    version: str | None
    current: bool
    """The recording this console is writing now."""
    score: Score
    events: int


class RecordingsOut(BaseModel):
    recordings: list[RecordingOut]
    recording: bool
    """Whether this console is recording (False in review mode or with recording off)."""
    current: str | None


class EventsOut(BaseModel):
    events: list[Event]


class FrameOut(BaseModel):
    t_ns: int
    seq: int
    world: dict[str, Any]
    plan: dict[str, Any] | None
    params: dict[str, float]
    state: str
    events: list[Event]


class WhatIfIn(BaseModel):
    """One moment (``t_ns``), a range (``from_ns``, ``to_ns``) or, with neither, the whole
    recording, re-planned with ``params`` on top of the weights in force at each tick."""

    model_config = _STRICT
    t_ns: int | None = Field(None, ge=0)
    from_ns: int | None = Field(None, ge=0)
    to_ns: int | None = Field(None, ge=0)
    params: dict[str, float] = Field(default_factory=dict, max_length=200)


class BookmarkIn(BaseModel):
    model_config = _STRICT
    t_ns: int = Field(ge=0)
    label: str = Field("", max_length=120)

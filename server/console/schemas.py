"""Every REST and WebSocket message of the console (DESIGN.md §4), in one module.

Every route declares its response model here, and the dashboard's TypeScript types are generated
from these models (``server.console.typegen``, into web/src/wire.gen.ts; a test fails when they
drift). The parameter models are built from the planner's one schema (``server.maps.params``):
names, bounds, units and help come from there, never written a second time. Inputs are strict:
``false`` is not a number, ``"1"`` is not a number, NaN is not a number, and unknown names are
refused.
"""

from __future__ import annotations

import re
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from server.console.settings import Opponents
from server.console.ticks import RunState, VisionHealth
from server.maps.inspect import FIELD_KINDS
from server.maps.params import PARAM_SPECS
from server.radio.stats import RadioStats
from server.sim.live import MAX_SPEED
from server.world import Command, Mode, RobotHealth, Role

_STRICT = ConfigDict(extra="forbid", strict=True)
CALIBRATION_NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,39}$"
"""A file name the console writes (a preset, a calibration): the presets' own rule."""
_SENT = ConfigDict(json_schema_serialization_defaults_required=True)
"""For messages the server sends whole: a field with a default is still always there."""
# The loop's own frozen dataclasses (``VisionHealth``, ``RadioStats``) are part of the contract as
# they are: pydantic validates, serialises and describes them like models, with no mirror here.
FieldKind = Literal[FIELD_KINDS]  # type: ignore[valid-type]


class RecorderHealth(BaseModel):
    status: Literal["recording", "failed", "closed"]
    path: str | None
    written: int
    dropped: int
    alarm: str | None
    """Why the recording stopped (a full disk, a read-only or lost folder); the match goes on."""


class MessageCounts(BaseModel):
    """What a league receiver made of its datagrams."""

    received: int
    decoded: int
    dropped: dict[str, int]
    """Datagrams dropped, by reason (``corrupt``, ``missing_fields``, ``empty``,
    ``bad_geometry``)."""
    last_error: str | None


class LeagueHealth(BaseModel):
    """League vision and the referee (``--source ssl``, docs/league.md)."""

    vision: MessageCounts
    referee: MessageCounts | None
    """None without ``--referee``."""
    tracked_frames: int
    """Merged camera views the tracker has taken."""
    cameras: list[int]
    gate: Literal["halt", "stop", "play"]
    command: str | None
    stage: str | None
    field_from_geometry: bool
    """Whether the field is the geometry packet's (else the default until one comes)."""


class Health(BaseModel):
    status: Literal["ok", "degraded"]
    """``degraded``: vision is stale, the radio link is down, the loop has stopped, or an alarm
    is raised (see ``alarms``)."""
    reasons: list[str] = []
    """Why it is degraded, one line each (``radio: write to ... timed out: ...``)."""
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
    league: LeagueHealth | None = None
    """With league vision: its message counts and tracking; None otherwise."""


class StageTiming(BaseModel):
    last_us: float
    p50_us: float
    p99_us: float


class Event(BaseModel):
    t_ns: int
    kind: str
    detail: str


class FieldInfo(BaseModel):
    """The field and the planner's grid over it (``server.field.FieldSpec``)."""

    length_m: float
    width_m: float
    goal_width_m: float
    goal_depth_m: float
    nx: int
    ny: int
    defence_depth_m: float = 0.0
    """The defence area's depth and width (a league geometry's); 0 when the field has none."""
    defence_width_m: float = 0.0


class Point(BaseModel):
    x: float
    y: float


class HomeSnapshot(BaseModel):
    id: int
    x: float
    y: float
    theta: float
    role: Role


class WorldSnapshot(BaseModel):
    """A world in the snapshot form of DESIGN.md §3 (``server.snapshot.world_to_dict``), metres."""

    field: FieldInfo
    ball: Point | None
    home: list[HomeSnapshot]
    opponents: list[Point]


class StateWorld(WorldSnapshot):
    t_ns: int


class RobotPlanSnapshot(BaseModel):
    id: int
    role: Role
    """The role the planner gave the robot this frame (reallocation may change it)."""
    command: Command
    target: Point
    health: RobotHealth
    """The planner's health monitor's judgement (docs/planner.md, "Health and reallocation")."""


class PlanSnapshot(BaseModel):
    """The Plan object of DESIGN.md §3 (``server.snapshot.plan_to_dict``)."""

    mode: Mode
    kicker: int | None
    robots: list[RobotPlanSnapshot]
    elapsed_us: float
    notes: list[str] | None = None
    """Only when the planner left notes (the route leaves the key out otherwise)."""


class SimState(BaseModel):
    paused: bool
    speed: float
    opponents: str
    failed: list[int]
    clock_s: float
    goals_for: int
    goals_against: int
    holding: bool
    truth: WorldSnapshot
    """The simulator's ground truth, to compare with what vision saw."""


class State(BaseModel):
    """The latest loop tick: what vision saw, what MAPS planned, how long each stage took."""

    seq: int
    t_ns: int
    state: str
    coordination: bool
    sent: bool
    world: StateWorld
    plan: PlanSnapshot | None
    timings: dict[str, StageTiming]
    loop_hz: float
    radio: RadioStats
    vision: VisionHealth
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


UNKNOWN_NAMES_SHOWN = 5
"""Unknown parameter names a 422 lists; the rest are only counted."""
_PARAM_NAMES = frozenset(spec.name for spec in PARAM_SPECS)


class _KnownNamesOnly(BaseModel):
    """Refuses unknown names in one pass before any field is validated: pydantic's own
    ``extra="forbid"`` builds one error per unknown name, and a 1 MiB body holds 90,000 of them
    (seconds on the event loop to build and send the list). The first few are named, with the
    count, in pydantic's own error form (so the 422's first line still starts with the name)."""

    model_config = _STRICT

    @model_validator(mode="before")
    @classmethod
    def _known_names(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        unknown = [name for name in data if name not in _PARAM_NAMES]
        if not unknown:
            return data
        why = PydanticCustomError(
            "extra_forbidden",
            "unknown parameter ({count} unknown in all)",
            {"count": len(unknown)},
        )
        first = [
            InitErrorDetails(type=why, loc=(str(name)[:60],), input=None)
            for name in unknown[:UNKNOWN_NAMES_SHOWN]
        ]
        raise ValidationError.from_exception_data("ParamsUpdate", first)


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
        __base__=_KnownNamesOnly,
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
    opponents: Opponents | None = None


class FailureIn(BaseModel):
    model_config = _STRICT
    failed: bool = Field(description="true: the robot stops obeying and stands still")


# --- the dashboard's own routes -------------------------------------------------------------


class DashboardInfo(BaseModel):
    """The dashboard's settings: opposition presets, speed bound, the 3D view's address."""

    version: str
    opponents: list[str]
    max_speed: float
    simulator: bool
    viser_url: str | None


class Session(BaseModel):
    ok: bool


class FieldDetail(BaseModel):
    """One working field of a tick, exactly (``GET /api/fields``), for the hover probe."""

    key: str
    seq: int
    chosen: tuple[int, int] | None
    """The planner's chosen cell [iy, ix]."""
    total: list[list[float]]
    elements: dict[str, list[list[float]]]


class ParamLogEntry(BaseModel):
    rev: int
    t_ns: int
    age_s: float
    by: str
    changes: dict[str, tuple[float, float]]
    """name -> [old, new]"""


class ParamsLog(BaseModel):
    rev: int
    entries: list[ParamLogEntry]


class Presets(BaseModel):
    presets: list[str]


class PresetSaved(BaseModel):
    saved: str
    params: dict[str, float]
    """The values that differ from the defaults (what the preset file holds)."""
    presets: list[str]


# --- weight tuning (maps-console tune from the console, docs/scaling.md) ----------------------


TuneObjective = Literal["goal-diff", "goals-for", "goals-against", "result"]
"""``server.tune.objective.OBJECTIVES`` (a test keeps the two the same)."""
TuneProfile = Literal["modern", "rr98"]
"""``server.sim.profile.PROFILE_NAMES`` (a test keeps the two the same)."""


class TuneIn(BaseModel):
    """``POST /api/tune``: a tune on the console's machine, with ``maps-console tune``'s options."""

    model_config = _STRICT
    params: str | None = Field(None, max_length=2000)
    """``a,b=lo:hi,...`` within the schema's bounds; None: the default search."""
    budget: int = Field(20, ge=1, le=1000)
    sessions_per_trial: int = Field(2, ge=1, le=100)
    """Training seeds per trial, each played against every opposition."""
    minutes: float = Field(1.0, gt=0, le=10, allow_inf_nan=False)
    opponents: list[Opponents] = Field(
        default_factory=lambda: ["stationary", "chaser"], min_length=1
    )
    objective: TuneObjective = "goal-diff"
    """Goals per 5 minutes (``goal-diff``, ``goals-for``, ``goals-against``), or ``result``: won
    1, drawn 0, lost -1 per session; locks and free balls break ties."""
    profile: TuneProfile = "modern"
    """The simulator's robots every session plays with."""
    sampler: Literal["tpe", "random"] = "tpe"
    seed: int = Field(0, ge=0, le=1_000_000)
    holdout: int = Field(4, ge=2, le=100)
    """Held-out seeds that re-score the best trials and the defaults at the end."""
    top: int = Field(3, ge=1, le=10)
    """How many of the best trials the held-out seeds re-score."""
    workers: int | None = Field(None, ge=1, le=64)
    """None: one per core."""
    window: int | None = Field(None, ge=1, le=256)
    """Trials in flight; with the seed it fixes the search's path. None: max(4, workers)."""
    preset: str = Field("tune-console", pattern=CALIBRATION_NAME_PATTERN)
    """The preset the best weights are saved as."""


class TuneTrial(BaseModel):
    model_config = _SENT
    trial: int
    state: Literal["complete", "failed"]
    objective: float | None
    params: dict[str, float]
    per_opponent: dict[str, float] | None = None
    """Goal difference per 5 minutes against each opposition."""
    error: str | None = None
    attempts: int = 1


class TuneInterval(BaseModel):
    """One weight set's held-out score: the mean per-session score and its 95 % interval."""

    model_config = _SENT
    mean: float
    ci_low: float | None
    """None with a single session."""
    ci_high: float | None
    sessions: int


class TuneVsDefaults(BaseModel):
    """A re-scored trial minus the defaults, session by session on the same held-out sessions."""

    model_config = _SENT
    diff: float
    se: float
    """-1 with a single session (no spread to measure)."""
    z: float = 2.0
    """Standard errors the interval spans: 1.96, Bonferroni-corrected for the trials re-scored."""
    ci_low: float | None = None
    ci_high: float | None = None
    sessions: int = 0
    beats: bool
    """The whole interval is above zero: better than the defaults beyond the noise."""


class TuneHeldOut(BaseModel):
    """One of the best trials, re-scored on the held-out seeds."""

    model_config = _SENT
    trial: int
    train_objective: float
    objective: float | None
    """On the held-out seeds; None if its re-score failed (``error``)."""
    holdout_ci: TuneInterval | None = None
    per_opponent: dict[str, float] | None = None
    vs_defaults: TuneVsDefaults | None = None
    error: str | None = None


class TuneDefaults(BaseModel):
    """The planner's defaults on the same training and held-out sessions."""

    model_config = _SENT
    objective: float | None
    """On the training seeds."""
    holdout_objective: float | None
    holdout_ci: TuneInterval | None = None
    per_opponent: dict[str, float] | None = None


class TuneBest(BaseModel):
    model_config = _SENT
    trial: int
    objective: float
    """On the held-out seeds."""
    train_objective: float
    params: dict[str, float]
    holdout_ci: TuneInterval | None = None
    per_opponent: dict[str, float] | None = None
    vs_defaults: TuneVsDefaults


class TuneStatus(BaseModel):
    model_config = _SENT
    state: Literal["idle", "running", "done", "stopped", "failed"]
    phase: Literal["search", "holdout"] | None = None
    """While running: the search, or the re-scoring of its best on the held-out seeds."""
    budget: int | None = None
    done: int = 0
    objective: TuneObjective | None = None
    profile: TuneProfile | None = None
    holdout_seeds: list[int] = Field(default_factory=list)
    """The seeds the best trials and the defaults are re-scored on at the end."""
    top: int | None = None
    trials: list[TuneTrial] = Field(default_factory=list)
    defaults: TuneDefaults | None = None
    """Set when the run is done, with the held-out verdict (``holdout``, ``best``)."""
    holdout: list[TuneHeldOut] = Field(default_factory=list)
    best: TuneBest | None = None
    preset: str | None = None
    error: str | None = None


# --- calibration (the calibration page) -------------------------------------------------------

CALIBRATION_NAME = re.compile(CALIBRATION_NAME_PATTERN)
CLASS_NAME = re.compile(r"^[a-z][a-z0-9_]{0,23}$")
Finite = Annotated[float, Field(allow_inf_nan=False)]
Channel = Annotated[int, Field(ge=0, le=255)]
# Lists, not tuples: strict mode takes a tuple only from Python, and bodies arrive parsed.
BGR = Annotated[list[Channel], Field(min_length=3, max_length=3)]
XY = Annotated[list[Finite], Field(min_length=2, max_length=2)]


class SamplesIn(BaseModel):
    model_config = _STRICT
    class_name: str = Field(pattern=CLASS_NAME.pattern)
    """A profile class (or a new blob class) the samples belong to."""
    bgr: list[BGR] = Field(min_length=5, max_length=20_000)
    """The sampled pixels' colours, blue-green-red, as the image shows them."""
    apply: bool = True


class PointPair(BaseModel):
    model_config = _STRICT
    px: XY
    field_m: XY


class HomographyIn(BaseModel):
    model_config = _STRICT
    points: list[PointPair] = Field(min_length=4, max_length=64)
    apply: bool = False


class ApplyIn(BaseModel):
    model_config = _STRICT
    calibration: dict[str, Any]
    """A calibration in its file form (``GET /api/calibration``'s ``calibration``)."""


class SaveIn(BaseModel):
    model_config = _STRICT
    name: str = Field(pattern=CALIBRATION_NAME.pattern)


class ColourClass(BaseModel):
    name: str
    bgr: tuple[int, int, int]
    blob: bool


class FieldPoint(BaseModel):
    name: str
    x_m: float
    y_m: float


class CalibrationInfo(BaseModel):
    """The calibration in use, its colour classes, the field's preset points, saved files."""

    calibration: dict[str, Any]
    """The file form (docs/vision.md)."""
    image_size: tuple[int, int]
    """[width, height] in pixels."""
    classes: list[ColourClass]
    field_points: list[FieldPoint]
    saved: list[str]
    has_frame: bool


class SamplesOut(BaseModel):
    class_name: str
    samples: int
    applied: bool
    colour_profile: dict[str, Any]


class HomographyOut(BaseModel):
    homography: list[list[float]]
    """3x3, field metres from pixels."""
    error_m: float
    residuals_m: list[float]
    applied: bool
    calibration: dict[str, Any]


class CalibrationSaved(BaseModel):
    name: str
    file: str
    bytes: int


# --- the live stream (WS /ws/live, docs/console.md) ---------------------------------------------


class Subscribe(BaseModel):
    """Client to server (text): replace this client's working-field subscriptions."""

    type: Literal["subscribe"]
    fields: list[str]


class FieldCatalogue(BaseModel):
    """The working fields a client may subscribe to, and their elements."""

    kinds: list[FieldKind]
    per_robot: list[FieldKind]
    robots: list[int]
    elements: dict[str, list[str]]
    """Each working field's element names, as the planner builds them for the latest world."""
    key: str
    """How to name a field: <field>[/<robot>][:<element>]."""
    subscribe: Subscribe
    """An example subscription message."""


class Hello(BaseModel):
    """The first WebSocket message (text): what the frames that follow describe."""

    model_config = _SENT

    type: Literal["hello"] = "hello"
    protocol: int
    field: FieldInfo
    params: list[ParamSpecOut]
    fields: FieldCatalogue
    frame_format: str


class Subscribed(BaseModel):
    """Server to client (text): the answer to a ``subscribe``."""

    model_config = _SENT

    type: Literal["subscribed"] = "subscribed"
    fields: list[str]
    """The accepted keys; frames carry these grids from now on."""
    rejected: dict[str, str]
    """{key: why} for each key refused."""


class StreamError(BaseModel):
    """Server to client (text): a message the server could not take; the stream goes on."""

    model_config = _SENT

    type: Literal["error"] = "error"
    message: str


HomeRow = tuple[int, int, int, int, Role]
"""[id, x_mm, y_mm, theta_mrad, role]"""
PlanRow = tuple[int, Command, int, int, RobotHealth, Role]
"""[id, command, target_x_mm, target_y_mm, health, role this frame]"""
Timing = tuple[int, int, int]
"""[last_us, p50_us, p99_us]"""


class FrameWorld(BaseModel):
    """What vision saw, in integer millimetres and milliradians."""

    ball: tuple[int, int] | None
    home: list[HomeRow]
    opponents: list[tuple[int, int]]


class FramePlan(BaseModel):
    mode: Mode
    kicker: int | None
    robots: list[PlanRow]
    elapsed_us: float


class FrameRadio(BaseModel):
    link_up: bool
    frames_per_s: float
    frames_sent: int
    dropped_stale: int
    last_error: str | None


class FrameSim(BaseModel):
    paused: bool
    speed: float
    opponents: str
    failed: list[int]
    clock_s: float
    score: tuple[int, int]
    """[goals for, goals against]"""
    holding: bool


class FrameBody(BaseModel):
    """The JSON part of a binary stream frame (built as a dict by ``server.console.wire``, which a
    test proves equal to this model's JSON). Keys the tick does not have are left out."""

    type: Literal["frame"]
    seq: int
    t_ns: int
    state: RunState
    sent: bool
    coordination: bool
    world: FrameWorld
    plan: FramePlan | None
    loop_hz: float
    timings: dict[str, Timing]
    vision: VisionHealth
    radio: FrameRadio
    sim: FrameSim | None = None
    """Only with the simulator."""
    events: list[Event] | None = None
    """This tick's events, when it has any."""
    chosen: dict[str, tuple[int, int]] | None = None
    """The planner's chosen cell [iy, ix] of each subscribed whole field."""


class ReplayStatus(BaseModel):
    """Server to client on ``/ws/replay`` (text): where the cursor is and how it moves; the
    answer to every op."""

    model_config = _SENT

    type: Literal["replay"] = "replay"
    t_ns: int
    start_ns: int
    end_ns: int
    playing: bool
    speed: float
    """Negative: backwards."""
    skip_stopped: bool
    ended: bool
    name: str | None = None


class ReplayHello(Hello):
    """The first message of ``/ws/replay``: the live hello, and the recording's span."""

    replay: ReplayStatus


WIRE_MODELS: tuple[type[BaseModel], ...] = (
    Hello,
    Subscribe,
    Subscribed,
    StreamError,
    FrameBody,
    ReplayStatus,
    ReplayHello,
)
"""The stream's messages, which no route declares (the REST models come from the app's routes)."""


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
    """The newest recorded tick at or before a time."""

    t_ns: int
    seq: int
    world: WorldSnapshot
    plan: PlanSnapshot | None
    params: dict[str, float]
    """The weights in force at that tick."""
    state: RunState
    events: list[Event]


class WhatIfFrame(BaseModel):
    t_ns: int
    seq: int
    recorded: PlanSnapshot
    replanned: PlanSnapshot
    changed: bool
    changed_robots: list[int]
    """Robots whose command or target differs."""


class RobotChanges(BaseModel):
    planned: int
    changed: int
    changed_fraction: float


class WhatIfOut(BaseModel):
    frames: list[WhatIfFrame]
    """One moment: its frame; a range: the changed frames (at most 500, see ``truncated``)."""
    frames_planned: int
    frames_changed: int
    changed_fraction: float
    per_robot: dict[str, RobotChanges]
    """By robot id: how often its decision (command and target) changes."""
    truncated: bool


class SeriesOut(BaseModel):
    """What the replay plots show, a row per tick (thinned evenly to at most 2000 rows)."""

    columns: list[str]
    rows: list[list[int | float | str | None]]
    every: int
    """One row in this many ticks."""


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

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

from pydantic import BaseModel, ConfigDict, Field, create_model

from server.console.settings import Opponents
from server.console.ticks import RunState, VisionHealth
from server.maps.inspect import FIELD_KINDS
from server.maps.params import PARAM_SPECS
from server.radio.stats import RadioStats
from server.sim.live import MAX_SPEED
from server.world import Command, Mode, RobotHealth, Role

_STRICT = ConfigDict(extra="forbid", strict=True)
_SENT = ConfigDict(json_schema_serialization_defaults_required=True)
"""For messages the server sends whole: a field with a default is still always there."""
# The loop's own frozen dataclasses (``VisionHealth``, ``RadioStats``) are part of the contract as
# they are: pydantic validates, serialises and describes them like models, with no mirror here.
FieldKind = Literal[FIELD_KINDS]  # type: ignore[valid-type]


class Health(BaseModel):
    status: Literal["ok", "degraded"]
    """``degraded``: vision is stale, the radio link is down or the loop has stopped."""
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


class FieldInfo(BaseModel):
    """The field and the planner's grid over it (``server.field.FieldSpec``)."""

    length_m: float
    width_m: float
    goal_width_m: float
    goal_depth_m: float
    nx: int
    ny: int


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
    opponents: Opponents | None = None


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


# --- calibration (the calibration page) -------------------------------------------------------

CALIBRATION_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,39}$")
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


WIRE_MODELS: tuple[type[BaseModel], ...] = (
    Hello,
    Subscribe,
    Subscribed,
    StreamError,
    FrameBody,
)
"""The stream's messages, which no route declares (the REST models come from the app's routes)."""

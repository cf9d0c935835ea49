"""The recording's topics and their JSON schemas (DESIGN.md §7), in one place for the writer and
for everything that reads recordings back.

The ``maps.*`` topics are what replay needs to show a tick exactly as the live dashboard did; the
``foxglove.*`` ones let Foxglove or Lichtblick show the match and the working fields with no
plugin (their schemas written from the field names of Foxglove's published JSON schemas).
"""

from __future__ import annotations

from typing import Any

FORMAT_VERSION = 2
"""Bumped when a reader of this version could not read what a writer now writes."""

WORLD = "/world"
PLAN = "/plan"
TICK = "/tick"
PARAMS = "/params"
RADIO_TX = "/radio/tx"
EVENTS = "/events"
STATS = "/stats"
SCENE = "/foxglove/scene"
FIELDS_PREFIX = "/fields/"
"""``/fields/<field>[/<robot>]``, one foxglove.Grid channel per working field."""

_NUMBER = {"type": "number"}
_INT = {"type": "integer"}
_XY = {"type": "object", "properties": {"x": _NUMBER, "y": _NUMBER}}
_NUMBER_MAP = {"type": "object", "additionalProperties": _NUMBER}
_TIME = {"type": "object", "properties": {"sec": _INT, "nsec": _INT}}
_VEC3 = {"type": "object", "properties": {"x": _NUMBER, "y": _NUMBER, "z": _NUMBER}}
_QUAT = {"type": "object", "properties": {"x": _NUMBER, "y": _NUMBER, "z": _NUMBER, "w": _NUMBER}}
_POSE = {"type": "object", "properties": {"position": _VEC3, "orientation": _QUAT}}
_COLOR = {"type": "object", "properties": {"r": _NUMBER, "g": _NUMBER, "b": _NUMBER, "a": _NUMBER}}
_SHAPE = {"type": "object", "properties": {"pose": _POSE, "size": _VEC3, "color": _COLOR}}
_WORLD = {
    "type": "object",
    "description": "World snapshot of DESIGN.md §3 with velocities and ages (metres, radians)",
    "properties": {
        "t_ns": _INT,
        "field": {"type": "object"},
        "ball": {"anyOf": [_XY, {"type": "null"}]},
        "home": {"type": "array", "items": {"type": "object"}},
        "opponents": {"type": "array", "items": _XY},
    },
}

MAPS_SCHEMAS: dict[str, tuple[str, dict[str, Any]]] = {
    WORLD: (
        "maps.World",
        {
            "type": "object",
            "description": "What vision saw, and the simulator's true world when simulated",
            "properties": {"seq": _INT, "world": _WORLD, "truth": _WORLD},
        },
    ),
    PLAN: (
        "maps.Plan",
        {
            "type": "object",
            "description": "The Plan of DESIGN.md §3 (targets unrounded) and the planner's memory "
            "going into the tick (mode and kicker, for hysteresis)",
            "properties": {
                "seq": _INT,
                "plan": {"type": "object"},
                "memory": {"anyOf": [{"type": "object"}, {"type": "null"}]},
            },
        },
    ),
    TICK: (
        "maps.Tick",
        {
            "type": "object",
            "description": "The rest of a live frame: run state, whether the plan was sent, "
            "per-stage timings [last, p50, p99] (us), vision and radio health, simulator status, "
            "and the revision of the weights in use (see /params)",
            "properties": {
                "seq": _INT,
                "t_ns": _INT,
                "state": {"enum": ["running", "paused", "halted"]},
                "sent": {"type": "boolean"},
                "coordination": {"type": "boolean"},
                "loop_hz": _NUMBER,
                "timings": {"type": "object"},
                "vision": {"type": "object"},
                "radio": {"type": "object"},
                "sim": {"type": "object"},
                "params_rev": _INT,
            },
        },
    ),
    PARAMS: (
        "maps.ParamsChange",
        {
            "type": "object",
            "description": "Every parameter change: revision, what changed, who, the full set",
            "properties": {
                "rev": _INT,
                "by": {"type": "string"},
                "changes": _NUMBER_MAP,
                "params": _NUMBER_MAP,
            },
        },
    ),
    RADIO_TX: (
        "maps.RadioTx",
        {
            "type": "object",
            "description": "The bytes the radio link wrote this tick (frame v1 of DESIGN.md §5)",
            "properties": {
                "data": {"type": "string", "contentEncoding": "base64"},
                "n_bytes": _INT,
            },
        },
    ),
    EVENTS: (
        "maps.Event",
        {
            "type": "object",
            "description": "Goals, free balls, locks, halts, operator actions, failures, "
            "parameter changes, bookmarks, recorder alarms",
            "properties": {
                "t_ns": _INT,
                "kind": {"type": "string"},
                "detail": {"type": "string"},
                "seq": _INT,
            },
        },
    ),
    STATS: (
        "maps.Stats",
        {
            "type": "object",
            "description": "Once a second: loop rate, radio, vision, the recorder's counters",
            "properties": {
                "loop_hz": _NUMBER,
                "radio": {"type": "object"},
                "recorder": {"type": "object"},
            },
        },
    ),
}

SCENE_UPDATE: tuple[str, dict[str, Any]] = (
    "foxglove.SceneUpdate",
    {
        "title": "foxglove.SceneUpdate",
        "description": "An update to the entities displayed in a 3D scene",
        "type": "object",
        "properties": {
            "deletions": {
                "type": "array",
                "items": {
                    "type": "object",
                    "properties": {"timestamp": _TIME, "type": _INT, "id": {"type": "string"}},
                },
            },
            "entities": {
                "type": "array",
                "items": {
                    "title": "foxglove.SceneEntity",
                    "type": "object",
                    "properties": {
                        "timestamp": _TIME,
                        "frame_id": {"type": "string"},
                        "id": {"type": "string"},
                        "lifetime": _TIME,
                        "frame_locked": {"type": "boolean"},
                        "metadata": {"type": "array", "items": {"type": "object"}},
                        "arrows": {"type": "array", "items": {"type": "object"}},
                        "cubes": {"type": "array", "items": _SHAPE},
                        "spheres": {"type": "array", "items": _SHAPE},
                        "cylinders": {"type": "array", "items": _SHAPE},
                        "lines": {"type": "array", "items": {"type": "object"}},
                        "triangles": {"type": "array", "items": {"type": "object"}},
                        "texts": {"type": "array", "items": {"type": "object"}},
                        "models": {"type": "array", "items": {"type": "object"}},
                    },
                },
            },
        },
    },
)

GRID: tuple[str, dict[str, Any]] = (
    "foxglove.Grid",
    {
        "title": "foxglove.Grid",
        "description": "A 2D grid of data",
        "type": "object",
        "properties": {
            "timestamp": _TIME,
            "frame_id": {"type": "string"},
            "pose": _POSE,
            "column_count": _INT,
            "cell_size": {"type": "object", "properties": {"x": _NUMBER, "y": _NUMBER}},
            "row_stride": _INT,
            "cell_stride": _INT,
            "fields": {
                "type": "array",
                "items": {
                    "type": "object",
                    "properties": {"name": {"type": "string"}, "offset": _INT, "type": _INT},
                },
            },
            "data": {"type": "string", "contentEncoding": "base64"},
        },
    },
)


def field_topic(key: str) -> str:
    """``kick_to`` -> ``/fields/kick_to``; ``attack_goto/3`` -> ``/fields/attack_goto/3``."""
    return FIELDS_PREFIX + key

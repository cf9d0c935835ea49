"""The recording's topics and their JSON schemas (DESIGN.md §7), in one place for the recorder
and for anything that reads recordings back."""

from __future__ import annotations

from typing import Any

_XY = {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}}}
_NUMBER_MAP = {"type": "object", "additionalProperties": {"type": "number"}}

WORLD = "/world"
PLAN = "/plan"
PARAMS = "/params"
RADIO_TX = "/radio/tx"
EVENTS = "/events"
STATS = "/stats"

SCHEMAS: dict[str, tuple[str, dict[str, Any]]] = {
    WORLD: (
        "maps.World",
        {
            "type": "object",
            "description": "What vision saw (world snapshot of DESIGN.md §3), metres and radians",
            "properties": {
                "seq": {"type": "integer"},
                "t_ns": {"type": "integer"},
                "ball": {"anyOf": [_XY, {"type": "null"}]},
                "home": {"type": "array", "items": {"type": "object"}},
                "opponents": {"type": "array", "items": _XY},
                "truth": {"description": "the simulator's true world, when simulated"},
            },
        },
    ),
    PLAN: (
        "maps.Plan",
        {
            "type": "object",
            "description": "The Plan object of DESIGN.md §3, and whether it went to the radio",
            "properties": {
                "seq": {"type": "integer"},
                "mode": {"enum": ["attack", "defend"]},
                "kicker": {"type": ["integer", "null"]},
                "robots": {"type": "array", "items": {"type": "object"}},
                "sent": {"type": "boolean"},
                "state": {"type": "string"},
            },
        },
    ),
    PARAMS: (
        "maps.ParamsChange",
        {
            "type": "object",
            "description": "Every parameter change: what changed, who changed it, the full set",
            "properties": {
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
            "description": "Radio frame v1 bytes as sent (base64), DESIGN.md §5",
            "properties": {
                "data": {"type": "string", "contentEncoding": "base64"},
                "n_bytes": {"type": "integer"},
                "offered": {"type": "boolean", "description": "re-encoded by the console"},
            },
        },
    ),
    EVENTS: (
        "maps.Event",
        {
            "type": "object",
            "description": "Goals, free balls, halts, stale vision, operator actions",
            "properties": {
                "kind": {"type": "string"},
                "detail": {"type": "string"},
                "t_ns": {"type": "integer"},
            },
        },
    ),
    STATS: (
        "maps.Stats",
        {
            "type": "object",
            "description": "Once a second: per-stage timings (us), loop rate, radio and vision",
            "properties": {
                "loop_hz": {"type": "number"},
                "timings": {"type": "object"},
                "radio": {"type": "object"},
                "vision": {"type": "object"},
            },
        },
    ),
}

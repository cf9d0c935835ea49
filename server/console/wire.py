"""The stream's wire encoding (docs/console.md, "Stream format"), encode and decode side by side.

A frame is one binary WebSocket message::

    "MF" | u8 version | u8 n_grids | u32 json_len | JSON (UTF-8) | n_grids x grid
    grid = u8 key_len | key (UTF-8) | u16 ny | u16 nx | f32 lo | f32 hi | ny*nx x u8 ([iy, ix])

A grid cell's value is ``lo + q * (hi - lo) / 255``: a 30x16 field is 480 bytes. The JSON part is
``schemas.FrameBody``; it is built here as a plain dict and encoded with orjson, because the loop
encodes one every tick (tests/console/test_wire.py proves the dict is the model's JSON, byte for
byte). The JSON part and each subscribed grid are encoded once per tick; a client's message is
their concatenation, built once per distinct set of subscriptions.
"""

from __future__ import annotations

import json
import math
import struct
import threading
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
import orjson

from server.console.ticks import Tick
from server.maps.inspect import parse_field_key, select_field, select_grid

PROTOCOL_VERSION = 1
FRAME_FORMAT = (
    "binary: 'MF' u8 version u8 n_grids u32 json_len, JSON, grids "
    "(u8 key_len, key, u16 ny, u16 nx, f32 lo, f32 hi, ny*nx u8); see docs/console.md"
)
_FLOAT32_MAX = float(np.finfo(np.float32).max)
MAGIC = b"MF"
_HEADER = struct.Struct("<2sBBI")
_GRID = struct.Struct("<HHff")


def quantise(grid: npt.NDArray[np.floating[Any]]) -> tuple[float, float, npt.NDArray[np.uint8]]:
    """(lo, hi, q) with q uint8 such that lo + q * (hi - lo) / 255 is within half a step."""
    values = np.asarray(grid, dtype=np.float32)
    lo, hi = float(values.min()), float(values.max())
    if not (np.isfinite(lo) and np.isfinite(hi)):
        values = np.nan_to_num(values, nan=0.0, posinf=0.0, neginf=0.0)
        lo, hi = float(values.min()), float(values.max())
    span = hi - lo
    scale = 255.0 / span if span > 0.0 else math.inf
    if not scale < _FLOAT32_MAX:
        # A flat grid, or one so nearly flat that a step is below float32's range: all zeros.
        return lo, hi, np.zeros(values.shape, dtype=np.uint8)
    q = np.rint((values - np.float32(lo)) * np.float32(scale))
    return lo, hi, np.clip(q, 0.0, 255.0).astype(np.uint8)


def encode_grid(key: str, grid: npt.NDArray[np.floating[Any]]) -> bytes:
    lo, hi, q = quantise(grid)
    name = key.encode()
    ny, nx = q.shape
    return bytes((len(name),)) + name + _GRID.pack(ny, nx, lo, hi) + q.tobytes()


def _mm(value_m: float) -> int:
    return round(value_m * 1000.0)


def frame_body(tick: Tick) -> dict[str, Any]:
    """The JSON part of a frame: positions in integer millimetres, angles in milliradians."""
    world = tick.world
    ball = world.ball
    body: dict[str, Any] = {
        "type": "frame",
        "seq": tick.seq,
        "t_ns": tick.t_ns,
        "state": tick.state.value,
        "sent": tick.sent,
        "coordination": tick.coordination,
        "world": {
            "ball": None if ball is None else [_mm(ball.x_m), _mm(ball.y_m)],
            "home": [
                [r.id, _mm(r.x_m), _mm(r.y_m), round(r.theta_rad * 1000.0), r.role.value]
                for r in world.home
            ],
            "opponents": [[_mm(o.x_m), _mm(o.y_m)] for o in world.opponents],
        },
        "plan": None,
        "loop_hz": round(tick.loop_hz, 1),
        "timings": {
            stage: [round(s.last_us), round(s.p50_us), round(s.p99_us)]
            for stage, s in tick.timings.items()
        },
        "vision": tick.vision.as_dict(),
        "radio": {
            "link_up": tick.radio.link_up,
            "frames_per_s": round(tick.radio.frames_per_s, 1),
            "frames_sent": tick.radio.frames_sent,
            "dropped_stale": tick.radio.dropped_stale,
            "last_error": tick.radio.last_error,
        },
    }
    plan = tick.plan
    if plan is not None:
        body["plan"] = {
            "mode": plan.mode.value,
            "kicker": plan.kicker,
            "robots": [
                [
                    r.id,
                    r.command.value,
                    _mm(r.target_x_m),
                    _mm(r.target_y_m),
                    r.health.value,
                    r.role.value,
                ]
                for r in plan.robots
            ],
            "elapsed_us": round(plan.elapsed_us, 1),
        }
    if tick.sim is not None:
        sim = tick.sim
        body["sim"] = {
            "paused": sim.paused,
            "speed": sim.speed,
            "opponents": sim.opponents,
            "failed": list(sim.failed),
            "clock_s": round(sim.clock_s, 2),
            "score": [sim.goals_for, sim.goals_against],
            "holding": sim.holding,
        }
    if tick.events:
        body["events"] = [event.as_dict() for event in tick.events]
    return body


def encode_body(body: dict[str, Any]) -> bytes:
    # orjson: the JSON part in a few microseconds (the stdlib takes ~20 us for a frame).
    return orjson.dumps(body)


def assemble(body_json: bytes, grids: list[bytes]) -> bytes:
    header = _HEADER.pack(MAGIC, PROTOCOL_VERSION, len(grids), len(body_json))
    return b"".join([header, body_json, *grids])


def decode_frame(data: bytes) -> tuple[dict[str, Any], dict[str, npt.NDArray[np.float32]]]:
    """A frame's JSON part and its grids (dequantised), checking the layout as it goes."""
    if len(data) < _HEADER.size:
        raise ValueError(f"a frame has at least {_HEADER.size} bytes, got {len(data)}")
    magic, version, n_grids, json_len = _HEADER.unpack_from(data)
    if magic != MAGIC or version != PROTOCOL_VERSION:
        raise ValueError(f"not a v{PROTOCOL_VERSION} frame (magic {magic!r}, version {version})")
    offset = _HEADER.size
    body = json.loads(data[offset : offset + json_len])
    offset += json_len
    grids: dict[str, npt.NDArray[np.float32]] = {}
    for _ in range(n_grids):
        key_len = data[offset]
        key = data[offset + 1 : offset + 1 + key_len].decode()
        offset += 1 + key_len
        ny, nx, lo, hi = _GRID.unpack_from(data, offset)
        offset += _GRID.size
        q = np.frombuffer(data, dtype=np.uint8, count=ny * nx, offset=offset).reshape(ny, nx)
        offset += ny * nx
        grids[key] = (lo + q.astype(np.float32) * np.float32((hi - lo) / 255.0)).astype(np.float32)
    if offset != len(data):
        raise ValueError(f"{len(data) - offset} bytes left over after the last grid")
    return body, grids


@dataclass
class Encoded:
    """One tick, encoded: the shared JSON part and every grid anyone asked for."""

    seq: int
    body: bytes
    grids: dict[str, bytes]
    _messages: dict[tuple[str, ...], bytes] = field(default_factory=dict)
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def message(self, keys: tuple[str, ...]) -> bytes:
        """The message for a client subscribed to ``keys`` (built once per distinct set)."""
        with self._lock:
            cached = self._messages.get(keys)
            if cached is None:
                cached = assemble(self.body, [self.grids[k] for k in keys if k in self.grids])
                self._messages[keys] = cached
            return cached


def encode_tick(tick: Tick, keys: frozenset[str]) -> Encoded:
    grids: dict[str, bytes] = {}
    chosen: dict[str, list[int]] = {}
    if keys and tick.fields is not None:
        for text in sorted(keys):
            key = parse_field_key(text)
            grid = select_grid(tick.fields, key)
            if grid is not None:
                grids[text] = encode_grid(text, grid)
                found = select_field(tick.fields, key)
                if key.element is None and found is not None and found.chosen is not None:
                    chosen[text] = list(found.chosen)
    body = frame_body(tick)
    if chosen:
        # The planner's chosen cell [iy, ix] of each subscribed whole field: the dashboard marks
        # it (an argmin of the quantised grid could pick a near-tie instead).
        body["chosen"] = chosen
    return Encoded(tick.seq, encode_body(body), grids)

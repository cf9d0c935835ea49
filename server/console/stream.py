"""The live stream (``WS /ws/live``): compact frames, encoded once per tick, latest wins per client.

A frame is one binary WebSocket message (docs/console.md, "Stream format")::

    "MF" | u8 version | u8 n_grids | u32 json_len | JSON (UTF-8) | n_grids x grid
    grid = u8 key_len | key (UTF-8) | u16 ny | u16 nx | f32 lo | f32 hi | ny*nx x u8 ([iy, ix])

A grid cell's value is ``lo + q * (hi - lo) / 255``: a 30x16 field is 480 bytes. The JSON part
and each subscribed grid are encoded once per tick; a client's message is their concatenation,
shared by every client with the same subscriptions. Each client has a one-frame slot (it sends
the newest frame when it is ready), so a slow client gets fewer frames and never grows a queue,
as viser's message buffer keeps only the newest update.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import math
import re
import struct
import threading
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
import orjson

from server.console.ticks import Tick
from server.maps.fields import WorkingField
from server.maps.planner import Inspection

PROTOCOL_VERSION = 1
_FLOAT32_MAX = float(np.finfo(np.float32).max)
MAGIC = b"MF"
_HEADER = struct.Struct("<2sBBI")
_GRID = struct.Struct("<HHff")
MAX_SUBSCRIPTIONS = 8
FIELD_KINDS = ("action_selection", "kick_to", "attack_goto", "defend_goto")
PER_ROBOT = ("attack_goto", "defend_goto")
_KEY = re.compile(
    r"^(?P<kind>[a-z_]+)(?:/(?P<robot>\d{1,3}))?(?::(?P<element>[A-Za-z0-9 _-]{1,40}))?$"
)
_CMD_NAMES = {"goto": "goto", "kick": "kick", "halt": "halt"}


class SubscriptionError(ValueError):
    """A field key a client asked for that cannot be one."""


@dataclass(frozen=True, slots=True)
class FieldKey:
    """A working field (``kick_to``), a robot's field (``attack_goto/3``) or one element of it
    (``attack_goto/3:clear path``)."""

    kind: str
    robot: int | None = None
    element: str | None = None

    def __str__(self) -> str:
        text = self.kind if self.robot is None else f"{self.kind}/{self.robot}"
        return text if self.element is None else f"{text}:{self.element}"


def parse_field_key(text: object) -> FieldKey:
    if not isinstance(text, str):
        raise SubscriptionError(f"a field key must be a string, got {json.dumps(text)}")
    match = _KEY.match(text)
    if match is None or match["kind"] not in FIELD_KINDS:
        raise SubscriptionError(
            f"{text!r}: expected <field>[/<robot>][:<element>] with field one of "
            f"{', '.join(FIELD_KINDS)}"
        )
    kind, robot = match["kind"], match["robot"]
    if kind in PER_ROBOT and robot is None:
        raise SubscriptionError(f"{text!r}: {kind} is per robot; ask for {kind}/<id>")
    if kind not in PER_ROBOT and robot is not None:
        raise SubscriptionError(f"{text!r}: {kind} is one field for the team, without a robot")
    return FieldKey(kind, None if robot is None else int(robot), match["element"])


def select_grid(fields: Inspection, key: FieldKey) -> npt.NDArray[np.float64] | None:
    """The grid ``key`` names in an inspection, or None when this tick has no such field."""
    found = select_field(fields, key)
    if found is None:
        return None
    if key.element is None:
        return found.total
    return next((grid for name, grid in found.elements if name == key.element), None)


def select_field(fields: Inspection, key: FieldKey) -> WorkingField | None:
    """The working field ``key`` belongs to (elements included), or None."""
    found: WorkingField | None
    if key.kind == "action_selection":
        found = fields.action_selection
    elif key.kind == "kick_to":
        found = fields.kick_to
    else:
        per_robot = fields.attack_goto if key.kind == "attack_goto" else fields.defend_goto
        found = per_robot.get(key.robot if key.robot is not None else -1)
    return found


def accept_keys(keys: list[object]) -> tuple[list[str], dict[str, str]]:
    """A client's requested field keys: (accepted, {rejected key: why}), at most
    ``MAX_SUBSCRIPTIONS`` of them."""
    accepted: list[str] = []
    rejected: dict[str, str] = {}
    for raw in keys[:64]:  # a bound on the work one message can ask for
        try:
            key = str(parse_field_key(raw))
        except SubscriptionError as error:
            rejected[str(raw)[:60]] = str(error)
            continue
        if len(accepted) >= MAX_SUBSCRIPTIONS:
            rejected[key] = f"at most {MAX_SUBSCRIPTIONS} fields per client"
        elif key not in accepted:
            accepted.append(key)
    return accepted, rejected


# --- encoding (and decoding, side by side) ---------------------------------------------------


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
                [r.id, _CMD_NAMES[r.command.value], _mm(r.target_x_m), _mm(r.target_y_m)]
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


# --- the broadcaster ---------------------------------------------------------------------------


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


class Client:
    """One viewer's latest-wins slot: ``next`` waits for a frame newer than the last one sent."""

    def __init__(self, hub: Broadcaster) -> None:
        self.hub = hub
        self.keys: tuple[str, ...] = ()
        self.sent_seq = -1
        self.frames_sent = 0
        self.wake = asyncio.Event()

    async def next(self) -> bytes:
        while True:
            latest = self.hub.latest
            if latest is not None and latest.seq != self.sent_seq:
                self.sent_seq = latest.seq
                self.frames_sent += 1
                return latest.message(self.keys)
            self.wake.clear()
            await self.wake.wait()


class Broadcaster:
    """Hands each tick to every client: encoded in the loop's thread, woken in the event loop's."""

    def __init__(self) -> None:
        self.latest: Encoded | None = None
        self.clients: set[Client] = set()
        self._keys: frozenset[str] = frozenset()
        self._aio: asyncio.AbstractEventLoop | None = None
        self._lock = threading.Lock()

    def attach(self, aio: asyncio.AbstractEventLoop) -> None:
        self._aio = aio

    # called from the match loop's thread
    def publish(self, tick: Tick) -> None:
        self.latest = encode_tick(tick, self._keys)
        aio = self._aio
        if aio is not None and self.clients and not aio.is_closed():
            # The event loop may close between the check and the call (at shutdown).
            with contextlib.suppress(RuntimeError):
                aio.call_soon_threadsafe(self._wake_all)

    def wants_fields(self) -> bool:
        return bool(self._keys)

    def lag(self) -> tuple[int, int]:
        """(clients, clients more than 2 frames behind the newest); call in the event loop."""
        latest = self.latest
        if latest is None:
            return len(self.clients), 0
        behind = sum(1 for c in self.clients if latest.seq - c.sent_seq > 2)
        return len(self.clients), behind

    # called in the event loop
    def _wake_all(self) -> None:
        for client in self.clients:
            client.wake.set()

    def join(self) -> Client:
        client = Client(self)
        self.clients.add(client)
        return client

    def leave(self, client: Client) -> None:
        self.clients.discard(client)
        self._refresh_keys()

    def subscribe(self, client: Client, keys: list[object]) -> tuple[list[str], dict[str, str]]:
        """Replace a client's subscriptions; returns (accepted keys, {rejected key: why})."""
        accepted, rejected = accept_keys(keys)
        client.keys = tuple(accepted)
        self._refresh_keys()
        return accepted, rejected

    def _refresh_keys(self) -> None:
        with self._lock:
            self._keys = frozenset(k for c in self.clients for k in c.keys)

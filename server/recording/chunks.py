"""One chunk of a recording read raw: its messages walked by the MCAP spec's layout, grouped
into ticks by the writer's order, and a tick's JSON parsed only when it is asked for.

The writer writes a tick's ``/tick`` message first and its world, plan, radio bytes and events
after it, in a row; so a ``/tick`` message starts a tick, and the messages before a chunk's first
``/tick`` end the previous chunk's last tick (a recovered file's chunks may cut a tick in two).
A seek then costs one decompression and one tick's JSON, not the JSON of the whole chunk.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import orjson
from mcap.opcode import Opcode

from server.console.ticks import LoopEvent
from server.recording import records, topics

Message = tuple[str, memoryview]
"""A message's topic and its data (JSON), a view into the decompressed chunk."""

_RECORD = struct.Struct("<BQ")
_MESSAGE_HEAD = struct.Struct("<HIQQ")
"""A Message record's channel id, sequence, log time and publish time (MCAP spec), then data."""


@dataclass
class TickRecord:
    """One tick's messages, decoded from JSON but not yet built into values."""

    seq: int
    t_ns: int = 0
    status: dict[str, Any] | None = None
    world: dict[str, Any] | None = None
    plan: dict[str, Any] | None = None
    radio_tx: bytes = b""
    events: list[LoopEvent] = field(default_factory=list)


@dataclass(slots=True)
class RawTick:
    """A tick's messages as the writer wrote them, not yet parsed."""

    t_ns: int
    """The log time of its ``/tick`` message (the tick's time)."""
    messages: list[Message]
    parsed: TickRecord | None = None


@dataclass(slots=True)
class RawChunk:
    lead: list[Message]
    """Messages before the first ``/tick``: the end of the previous chunk's last tick."""
    ticks: list[RawTick]
    times: list[int]
    """Each tick's time, for bisection."""


def messages(data: bytes, wanted: dict[int, str]) -> Iterator[tuple[str, int, memoryview]]:
    """(topic, log time, data) of the chunk's messages on the ``wanted`` channels, in file order.

    mcap's own chunk reader builds an object for every record, the Foxglove topics' too, which
    was most of a seek's time; this walks the records by the spec's layout and skips the rest.
    """
    view = memoryview(data)
    pos, end = 0, len(data)
    head = _MESSAGE_HEAD.size
    while pos + _RECORD.size <= end:
        opcode, length = _RECORD.unpack_from(data, pos)
        body = pos + _RECORD.size
        pos = body + length
        if pos > end or (opcode == Opcode.MESSAGE and length < head):
            raise EOFError("a record runs past the end of its chunk")
        if opcode != Opcode.MESSAGE:
            continue
        channel, _, log_time, _ = _MESSAGE_HEAD.unpack_from(data, body)
        topic = wanted.get(channel)
        if topic is not None:
            yield topic, log_time, view[body + head : pos]


def scan(data: bytes, wanted: dict[int, str]) -> RawChunk:
    """The chunk's ticks, grouped by the writer's order, nothing parsed."""
    chunk = RawChunk([], [], [])
    current = chunk.lead
    for topic, log_time, data_view in messages(data, wanted):
        if topic == topics.TICK:
            tick = RawTick(log_time, [])
            chunk.ticks.append(tick)
            chunk.times.append(log_time)
            current = tick.messages
        current.append((topic, data_view))
    return chunk


def parse(raw: RawTick) -> TickRecord | None:
    """The tick's messages parsed (cached on ``raw``); None for one without its world."""
    if raw.parsed is not None:
        return raw.parsed
    status = orjson.loads(raw.messages[0][1])
    seq = status.get("seq")
    if not isinstance(seq, int):
        return None
    rec = TickRecord(seq, int(status["t_ns"]), status)
    for topic, data in raw.messages[1:]:
        body = orjson.loads(data)
        if body.get("seq") != seq:
            continue  # an event from outside the loop (a bookmark): not part of a frame
        if topic == topics.WORLD:
            rec.world = body
        elif topic == topics.PLAN:
            rec.plan = body
        elif topic == topics.RADIO_TX:
            rec.radio_tx = records.base64_bytes(body["data"])
        elif topic == topics.EVENTS:
            rec.events.append(records.event_from_body(body))
    if rec.world is None:
        return None
    raw.parsed = rec
    return rec


def incomplete(raw: RawTick) -> bool:
    """True when a tick may go on in the next chunk: its world, or its plan, is not here."""
    present = {topic for topic, _ in raw.messages}
    if topics.WORLD not in present:
        return True
    if topics.PLAN in present:
        return False
    return bool(orjson.loads(raw.messages[0][1]).get("planned", False))

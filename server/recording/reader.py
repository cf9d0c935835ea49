"""Reading a finished recording by its index: the tick at any time, the one after or before it.

A seek reads the summary's chunk indexes (mcap's seeking reader), finds the one chunk holding
the time asked for by bisection, and decodes only that chunk; a few decoded chunks are kept, so
playing forward or stepping decodes each chunk once. A tick's messages share its ``seq``, which
is how they are put back together (a chunk may end in the middle of a tick).
"""

from __future__ import annotations

import bisect
import struct
import threading
from collections import OrderedDict
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

import orjson
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import Chunk, ChunkIndex
from mcap.stream_reader import get_chunk_data_stream

from server.console.ticks import LoopEvent, Tick
from server.maps.params import DEFAULT_PARAMS, ParamError, Params
from server.recording import records, topics
from server.recording.catalogue import RecordingError, open_mcap

CHUNKS_KEPT = 8
_FRAME_TOPICS = (topics.TICK, topics.WORLD, topics.PLAN, topics.RADIO_TX, topics.EVENTS)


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


_RECORD = struct.Struct("<BQ")
_MESSAGE_CHANNEL = struct.Struct("<H")
_MESSAGE_HEAD = 2 + 4 + 8 + 8
"""A Message record's channel id, sequence, log time and publish time (MCAP spec), then data."""


def _frame_messages(data: bytes, wanted: dict[int, str]) -> Iterator[tuple[str, memoryview]]:
    """(topic, data) of the chunk's messages on the ``wanted`` channels, in file order.

    mcap's own chunk reader builds an object for every record, the Foxglove topics' too, which
    was most of a seek's time; this walks the records by the spec's layout and skips the rest.
    """
    view = memoryview(data)
    pos, end = 0, len(data)
    while pos + _RECORD.size <= end:
        opcode, length = _RECORD.unpack_from(data, pos)
        body = pos + _RECORD.size
        pos = body + length
        if pos > end:
            raise EOFError("a record runs past the end of its chunk")
        if opcode != Opcode.MESSAGE:
            continue
        topic = wanted.get(_MESSAGE_CHANNEL.unpack_from(data, body)[0])
        if topic is not None:
            yield topic, view[body + _MESSAGE_HEAD : pos]


@dataclass(frozen=True, slots=True)
class PlanRecord:
    """A planned tick as what-if reads it: the world and the plan with the planner's memory."""

    seq: int
    t_ns: int
    world: dict[str, Any]
    plan: dict[str, Any]


def _add(rec: TickRecord, topic: str, body: dict[str, Any]) -> None:
    if topic == topics.TICK:
        rec.status, rec.t_ns = body, body["t_ns"]
    elif topic == topics.WORLD:
        rec.world = body
    elif topic == topics.PLAN:
        rec.plan = body
    elif topic == topics.RADIO_TX:
        rec.radio_tx = records.base64_bytes(body["data"])
    elif topic == topics.EVENTS:
        rec.events.append(records.event_from_body(body))


def _merge(rec: TickRecord, rest: TickRecord) -> None:
    rec.world = rec.world if rec.world is not None else rest.world
    rec.plan = rec.plan if rec.plan is not None else rest.plan
    rec.radio_tx = rec.radio_tx or rest.radio_tx
    rec.events.extend(rest.events)


def check_format(metadata: dict[str, dict[str, str]], name: str) -> None:
    """A recording written by a newer console, in a format this one cannot read, says so."""
    match = metadata.get("match", {})
    try:
        found = int(match.get("format", "1"))
    except ValueError:
        found = 0
    if found > topics.FORMAT_VERSION:
        raise RecordingError(
            f"{name}: written by a newer version (maps-console {match.get('version', '?')}, "
            f"recording format {found}; this console reads up to {topics.FORMAT_VERSION})"
        )
    if found < topics.FORMAT_VERSION:
        raise RecordingError(
            f"{name}: recording format {found} is older than replay (format "
            f"{topics.FORMAT_VERSION}): it can be listed, not replayed"
        )


class RecordingReader:
    """A finished (or recovered) recording, opened for seeking. Thread-safe."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._stream: BinaryIO = open_mcap(path)
        self._lock = threading.Lock()
        try:
            self._reader = SeekingReader(self._stream, record_size_limit=1 << 28)
            summary = self._reader.get_summary()
            self.metadata = {m.name: dict(m.metadata) for m in self._reader.iter_metadata()}
        except (McapError, ValueError, struct.error, EOFError) as error:
            self._stream.close()
            raise RecordingError(f"{path.name}: damaged index ({type(error).__name__})") from None
        if summary is None or not summary.chunk_indexes:
            self._stream.close()
            raise RecordingError(f"{path.name}: has no index (an unfinished file: recover it)")
        try:
            check_format(self.metadata, path.name)
        except RecordingError:
            self._stream.close()
            raise
        self._chunks: list[ChunkIndex] = sorted(
            summary.chunk_indexes, key=lambda c: (c.message_start_time, c.chunk_start_offset)
        )
        self._starts = [c.message_start_time for c in self._chunks]
        self._plan_topic = {
            cid: ch.topic
            for cid, ch in summary.channels.items()
            if ch.topic in (topics.WORLD, topics.PLAN)
        }
        self._frame_topic = {
            cid: ch.topic for cid, ch in summary.channels.items() if ch.topic in _FRAME_TOPICS
        }
        stats = summary.statistics
        self.start_ns = stats.message_start_time if stats is not None else self._starts[0]
        self.end_ns = (
            stats.message_end_time if stats is not None else self._chunks[-1].message_end_time
        )
        self._decoded: OrderedDict[int, list[TickRecord]] = OrderedDict()
        self._params = self._read_params()

    def close(self) -> None:
        with self._lock:
            self._stream.close()

    def __enter__(self) -> RecordingReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- the index ---------------------------------------------------------------------------

    def _messages(self, index: ChunkIndex, wanted: dict[int, str]) -> list[tuple[str, memoryview]]:
        try:
            self._stream.seek(index.chunk_start_offset + 1 + 8)
            chunk = Chunk.read(ReadDataStream(self._stream))
            stream, length = get_chunk_data_stream(chunk)
            return list(_frame_messages(stream.read(length), wanted))
        except (McapError, ValueError, struct.error, EOFError, OSError) as error:
            raise RecordingError(
                f"{self.path.name}: damaged chunk at byte {index.chunk_start_offset} "
                f"({type(error).__name__})"
            ) from None

    def plans(self, from_ns: int | None = None, to_ns: int | None = None) -> Iterator[PlanRecord]:
        """Every planned tick's world and plan in [from_ns, to_ns], in order: only what a
        re-plan needs, read a chunk at a time without the cache (what-if reads it once)."""
        lo = self.start_ns if from_ns is None else from_ns
        hi = self.end_ns if to_ns is None else to_ns
        worlds: dict[int, dict[str, Any]] = {}
        for i in range(self._chunk_of(lo), len(self._chunks)):
            index = self._chunks[i]
            if index.message_start_time > hi:
                break
            with self._lock:
                messages = self._messages(index, self._plan_topic)
            for topic, data in messages:
                body = orjson.loads(data)
                seq = body.get("seq")
                if topic == topics.WORLD:
                    worlds[seq] = body
                    continue
                world = worlds.pop(seq, None)
                t_ns = int(body.get("t_ns", -1))
                if world is not None and lo <= t_ns <= hi:
                    yield PlanRecord(seq, t_ns, world, body)
                if len(worlds) > 8:  # worlds of ticks that were not planned
                    worlds = {k: w for k, w in worlds.items() if k > seq}

    def _partials(self, i: int) -> dict[int, TickRecord]:
        """Chunk ``i``'s messages by tick (a tick cut by the chunk's edge is partial here)."""
        index = self._chunks[i]
        # The chunk at its offset, as mcap's seeking reader reads it (but this one chunk only).
        messages = self._messages(index, self._frame_topic)
        by_seq: dict[int, TickRecord] = {}
        for topic, data in messages:
            body = orjson.loads(data)
            seq = body.get("seq")
            if not isinstance(seq, int):
                continue  # an event from outside the loop (a bookmark): not part of a frame
            rec = by_seq.get(seq)
            if rec is None:
                rec = by_seq[seq] = TickRecord(seq)
            _add(rec, topic, body)
        return by_seq

    def _read_chunk(self, i: int) -> list[TickRecord]:
        """Chunk ``i``'s ticks in order (from the cache when decoded lately); a tick that
        starts here and ends in the next chunk is completed from it."""
        cached = self._decoded.get(i)
        if cached is not None:
            self._decoded.move_to_end(i)
            return cached
        by_seq = self._partials(i)
        if by_seq and i + 1 < len(self._chunks):
            last = by_seq[max(by_seq)]
            planned = last.status is not None and last.status.get("planned", False)
            if last.status is not None and (last.world is None or (planned and last.plan is None)):
                rest = self._partials(i + 1).get(last.seq)
                if rest is not None:
                    _merge(last, rest)
        ticks = sorted(
            (r for r in by_seq.values() if r.status is not None and r.world is not None),
            key=lambda r: r.seq,
        )
        self._decoded[i] = ticks
        if len(self._decoded) > CHUNKS_KEPT:
            self._decoded.popitem(last=False)
        return ticks

    def _chunk_of(self, t_ns: int) -> int:
        return max(bisect.bisect_right(self._starts, t_ns) - 1, 0)

    def _read_params(self) -> dict[int, Params]:
        out: dict[int, Params] = {}
        for _, _, message in self._reader.iter_messages(
            topics=[topics.PARAMS], log_time_order=False
        ):
            body = orjson.loads(message.data)
            try:
                out[int(body["rev"])] = records.params_from_body(body)
            except (KeyError, TypeError, ValueError, ParamError):
                continue
        return out

    def params_at(self, rev: int) -> Params:
        return self._params.get(rev, DEFAULT_PARAMS)

    # --- ticks -------------------------------------------------------------------------------

    def build(self, rec: TickRecord) -> Tick:
        assert rec.status is not None
        assert rec.world is not None
        return records.tick_from_bodies(
            rec.status,
            rec.world,
            rec.plan,
            self.params_at(int(rec.status.get("params_rev", 0))),
            tuple(rec.events),
            rec.radio_tx,
        )

    def record_at(self, t_ns: int) -> TickRecord | None:
        """The newest tick at or before ``t_ns`` (the first tick for earlier times)."""
        with self._lock:
            i = self._chunk_of(t_ns)
            while i >= 0:
                ticks = self._read_chunk(i)
                times = [r.t_ns for r in ticks]
                k = bisect.bisect_right(times, t_ns) - 1
                if k >= 0:
                    return ticks[k]
                i -= 1
            return self._first()

    def _first(self) -> TickRecord | None:
        for i in range(len(self._chunks)):
            ticks = self._read_chunk(i)
            if ticks:
                return ticks[0]
        return None

    def record_after(self, t_ns: int) -> TickRecord | None:
        """The first tick strictly after ``t_ns``."""
        with self._lock:
            for i in range(self._chunk_of(t_ns), len(self._chunks)):
                ticks = self._read_chunk(i)
                times = [r.t_ns for r in ticks]
                k = bisect.bisect_right(times, t_ns)
                if k < len(ticks):
                    return ticks[k]
            return None

    def record_before(self, t_ns: int) -> TickRecord | None:
        """The last tick strictly before ``t_ns``."""
        with self._lock:
            for i in range(self._chunk_of(t_ns), -1, -1):
                ticks = self._read_chunk(i)
                times = [r.t_ns for r in ticks]
                k = bisect.bisect_left(times, t_ns) - 1
                if k >= 0:
                    return ticks[k]
            return None

    def tick_at(self, t_ns: int) -> Tick | None:
        rec = self.record_at(t_ns)
        return None if rec is None else self.build(rec)

    def records(self, from_ns: int | None = None, to_ns: int | None = None) -> Iterator[TickRecord]:
        """Every tick in [from_ns, to_ns], in order, a chunk at a time."""
        lo = self.start_ns if from_ns is None else from_ns
        hi = self.end_ns if to_ns is None else to_ns
        i = self._chunk_of(lo)
        seen = -1
        while i < len(self._chunks) and self._chunks[i].message_start_time <= hi:
            with self._lock:
                ticks = self._read_chunk(i)
            for rec in ticks:
                if lo <= rec.t_ns <= hi and rec.seq > seen:
                    seen = rec.seq
                    yield rec
            i += 1

    def events(self) -> list[LoopEvent]:
        """Every event of the match, in time order (read only from chunks that hold events)."""
        with self._lock:
            found = [
                records.event_from_body(orjson.loads(message.data))
                for _, _, message in self._reader.iter_messages(topics=[topics.EVENTS])
            ]
        return sorted(found, key=lambda e: e.t_ns)

    def tick_after(self, t_ns: int) -> Tick | None:
        rec = self.record_after(t_ns)
        return None if rec is None else self.build(rec)

    def tick_before(self, t_ns: int) -> Tick | None:
        rec = self.record_before(t_ns)
        return None if rec is None else self.build(rec)

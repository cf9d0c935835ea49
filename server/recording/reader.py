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
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import orjson
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.reader import SeekingReader
from mcap.records import Chunk, ChunkIndex
from mcap.stream_reader import get_chunk_data_stream

from server.console.ticks import LoopEvent, Tick
from server.maps.params import DEFAULT_PARAMS, ParamError, Params
from server.recording import chunks, records, topics
from server.recording.catalogue import RecordingError, open_mcap
from server.recording.chunks import RawChunk, TickRecord

CHUNKS_KEPT = 8
_FRAME_TOPICS = (topics.TICK, topics.WORLD, topics.PLAN, topics.RADIO_TX, topics.EVENTS)


@dataclass(frozen=True, slots=True)
class PlanRecord:
    """A planned tick as what-if reads it: the world and the plan with the planner's memory."""

    seq: int
    t_ns: int
    world: dict[str, Any]
    plan: dict[str, Any]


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
        self._scanned: OrderedDict[int, RawChunk] = OrderedDict()
        self._params = self._read_params()

    def close(self) -> None:
        with self._lock:
            self._stream.close()

    def __enter__(self) -> RecordingReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- the index ---------------------------------------------------------------------------

    def _data(self, i: int) -> bytes:
        """Chunk ``i`` decompressed (read at its offset, as mcap's seeking reader reads it)."""
        index = self._chunks[i]
        try:
            self._stream.seek(index.chunk_start_offset + 1 + 8)
            chunk = Chunk.read(ReadDataStream(self._stream))
            stream, length = get_chunk_data_stream(chunk)
            data: bytes = stream.read(length)
            return data
        except (McapError, ValueError, struct.error, EOFError, OSError) as error:
            raise self._damaged(i, error) from None

    def _damaged(self, i: int, error: Exception) -> RecordingError:
        offset = self._chunks[i].chunk_start_offset
        return RecordingError(
            f"{self.path.name}: damaged chunk at byte {offset} ({type(error).__name__})"
        )

    def plans(self, from_ns: int | None = None, to_ns: int | None = None) -> Iterator[PlanRecord]:
        """Every planned tick's world and plan in [from_ns, to_ns], in order: only what a
        re-plan needs, read a chunk at a time without the cache (what-if reads it once)."""
        lo = self.start_ns if from_ns is None else from_ns
        hi = self.end_ns if to_ns is None else to_ns
        worlds: dict[int, dict[str, Any]] = {}
        for i in range(self._chunk_of(lo), len(self._chunks)):
            if self._chunks[i].message_start_time > hi:
                break
            with self._lock:
                data = self._data(i)
            try:
                found = list(chunks.messages(data, self._plan_topic))
            except EOFError as error:
                raise self._damaged(i, error) from None
            for topic, _, view in found:
                body = orjson.loads(view)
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

    def _scan(self, i: int) -> RawChunk:
        """Chunk ``i``'s ticks, unparsed (from the cache when read lately); a tick that starts
        here and goes on in the next chunk is completed from it."""
        cached = self._scanned.get(i)
        if cached is not None:
            self._scanned.move_to_end(i)
            return cached
        try:
            found = chunks.scan(self._data(i), self._frame_topic)
            if found.ticks and i + 1 < len(self._chunks) and chunks.incomplete(found.ticks[-1]):
                found.ticks[-1].messages.extend(
                    chunks.scan(self._data(i + 1), self._frame_topic).lead
                )
        except (EOFError, orjson.JSONDecodeError) as error:
            raise self._damaged(i, error) from None
        self._scanned[i] = found
        if len(self._scanned) > CHUNKS_KEPT:
            self._scanned.popitem(last=False)
        return found

    def _parsed(self, i: int, k: int) -> TickRecord | None:
        try:
            return chunks.parse(self._scan(i).ticks[k])
        except (orjson.JSONDecodeError, KeyError, TypeError, ValueError) as error:
            raise self._damaged(i, error) from None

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
            for i, k in self._walk(self._chunk_of(t_ns), t_ns, back=True, strict=False):
                rec = self._parsed(i, k)
                if rec is not None:
                    return rec
            for i, k in self._walk(0, -1, back=False, strict=True):
                rec = self._parsed(i, k)
                if rec is not None:
                    return rec
            return None

    def record_after(self, t_ns: int) -> TickRecord | None:
        """The first tick strictly after ``t_ns``."""
        with self._lock:
            for i, k in self._walk(self._chunk_of(t_ns), t_ns, back=False, strict=True):
                rec = self._parsed(i, k)
                if rec is not None:
                    return rec
            return None

    def record_before(self, t_ns: int) -> TickRecord | None:
        """The last tick strictly before ``t_ns``."""
        with self._lock:
            for i, k in self._walk(self._chunk_of(t_ns), t_ns, back=True, strict=True):
                rec = self._parsed(i, k)
                if rec is not None:
                    return rec
            return None

    def _walk(self, i: int, t_ns: int, *, back: bool, strict: bool) -> Iterator[tuple[int, int]]:
        """(chunk, tick) positions from the tick nearest ``t_ns`` on, backwards (at or before,
        or strictly before) or forwards (strictly after), chunk by chunk."""
        step = -1 if back else 1
        first = True
        while 0 <= i < len(self._chunks):
            times = self._scan(i).times
            if not first:
                k = len(times) - 1 if back else 0
            elif back:
                k = (bisect.bisect_left if strict else bisect.bisect_right)(times, t_ns) - 1
            else:
                k = bisect.bisect_right(times, t_ns)
            first = False
            while 0 <= k < len(times):
                yield i, k
                k += step
            i += step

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
                count = len(self._scan(i).ticks)
                found = [self._parsed(i, k) for k in range(count)]
            for rec in found:
                if rec is not None and lo <= rec.t_ns <= hi and rec.seq > seen:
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

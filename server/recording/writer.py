"""The match recorder: one MCAP file per match with JSON-schema channels (DESIGN.md §7).

A writer thread takes ticks from a bounded queue (a slow disk drops records, counted, and never
stalls the loop), writes zstd chunks and flushes about every second, so a killed process loses
at most about a second. The file is ``match-<time>-<pid>.mcap.part`` while written and renamed
to ``.mcap`` when finished: a ``.part`` file is one a crash left, to be recovered.

The disk is allowed to fail: a folder that cannot be written at start-up, a full disk, a folder
removed under the recorder or a failing close each raise an alarm (health, the stream's events,
``/events``) and the match goes on; the events are always kept in memory too, so the console can
still list them when the file cannot take them.
"""

from __future__ import annotations

import contextlib
import errno
import os
import queue
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import IO, Any

import orjson
from mcap.writer import CompressionType, Writer

from server import __version__
from server.console.ticks import LoopEvent, Tick
from server.maps.params import Params
from server.maps.planner import fields_as_planned
from server.recording import foxglove, records, topics
from server.world import Mode

FLUSH_EVERY_S = 0.5
CHUNK_BYTES = 16 * 1024 * 1024
"""Larger than anything the queue can hold, so chunks end only at the flushes, between ticks
(a kill loses at most about half a second; a tick is never cut in two)."""
QUEUE_TICKS = 600
PART_SUFFIX = ".part"
FIELDS_EVERY_TICKS = 6
"""The working fields go to ``/fields/*`` (for Foxglove) at 10 Hz of a 60 Hz loop: replay does
not need them (it recomputes them exactly from the world and the weights), a viewer's eye does."""
EVENTS_KEPT = 10_000
ALARM = "recorder_alarm"

Opener = Callable[[Path], IO[bytes]]


def _open_exclusive(path: Path) -> IO[bytes]:
    return open(path, "xb")


def _reason(error: OSError) -> str:
    if error.errno == errno.ENOSPC:
        return "the disk is full (No space left on device)"
    if error.errno in (errno.EROFS, errno.EACCES, errno.EPERM):
        return f"cannot write there ({error.strerror})"
    return f"{type(error).__name__}: {error.strerror or error}"


@dataclass(frozen=True, slots=True)
class RecorderHealth:
    status: str
    """``recording``, ``failed`` (an alarm is raised; the match goes on) or ``closed``."""
    path: str | None
    written: int
    dropped: int
    alarm: str | None

    def as_dict(self) -> dict[str, Any]:
        return {
            "status": self.status,
            "path": self.path,
            "written": self.written,
            "dropped": self.dropped,
            "alarm": self.alarm,
        }


class Recorder:
    """Records ticks, parameter changes and events to ``directory``; ``close`` finishes the file.

    Never raises into the caller: a folder it cannot write gives a recorder with its alarm up.
    """

    def __init__(
        self,
        directory: Path,
        *,
        metadata: dict[str, str] | None = None,
        opener: Opener = _open_exclusive,
        fields_every_ticks: int = FIELDS_EVERY_TICKS,
        clock_ns: Callable[[], int] = time.monotonic_ns,
    ) -> None:
        self.directory = directory
        stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
        self.path = directory / f"match-{stamp}-{os.getpid()}.mcap"
        self.part_path = self.path.with_name(self.path.name + PART_SUFFIX)
        self.fields_every_ticks = fields_every_ticks
        self._clock_ns = clock_ns
        self.events: deque[LoopEvent] = deque(maxlen=EVENTS_KEPT)
        """Every event recorded, also kept here (the disk may not have taken them)."""
        self.dropped = 0
        self.written = 0
        self.alarm: str | None = None
        self._alarms: deque[LoopEvent] = deque()
        self._params_rev = 0
        self._locks_seen = 0
        self._last_stats_ns: int | None = None
        self._closed = False
        self._finished = False
        self._queue: queue.Queue[tuple[str, Any]] = queue.Queue(QUEUE_TICKS)
        self._file: IO[bytes] | None = None
        self._writer: Writer | None = None
        self._channels: dict[str, int] = {}
        self._grid_schema = 0
        self._log_ns = 0
        self._flushed_log_ns = -1
        try:
            directory.mkdir(parents=True, exist_ok=True)
            self._file = opener(self.part_path)
            self._start(metadata or {})
        except OSError as error:
            self._fail(f"cannot record in {directory}: {_reason(error)}")
        self._thread = threading.Thread(target=self._run, name="recorder", daemon=True)
        self._thread.start()

    def _start(self, metadata: dict[str, str]) -> None:
        assert self._file is not None
        writer = Writer(self._file, chunk_size=CHUNK_BYTES, compression=CompressionType.ZSTD)
        writer.start(profile="", library=f"maps-console {__version__}")
        for topic, (name, schema) in topics.MAPS_SCHEMAS.items():
            schema_id = writer.register_schema(name, "jsonschema", orjson.dumps(schema))
            self._channels[topic] = writer.register_channel(topic, "json", schema_id)
        name, schema = topics.SCENE_UPDATE
        scene_schema = writer.register_schema(name, "jsonschema", orjson.dumps(schema))
        self._channels[topics.SCENE] = writer.register_channel(topics.SCENE, "json", scene_schema)
        name, schema = topics.GRID
        self._grid_schema = writer.register_schema(name, "jsonschema", orjson.dumps(schema))
        writer.add_metadata(
            "match",
            {
                "started_utc": datetime.now(UTC).isoformat(),
                "started_monotonic_ns": str(time.monotonic_ns()),
                "version": __version__,
                "format": str(topics.FORMAT_VERSION),
                "fields_every_ticks": str(self.fields_every_ticks),
                **metadata,
            },
        )
        writer.flush()  # type: ignore[no-untyped-call]  # mcap: unannotated
        self._writer = writer

    # --- the loop's side (never blocks, never raises) ------------------------------------------

    def _put(self, kind: str, item: Any) -> None:
        if self._closed or self._writer is None:
            if kind == "tick":
                self.dropped += 1
            return
        try:
            self._queue.put_nowait((kind, item))
        except queue.Full:
            self.dropped += 1

    def record_tick(self, tick: Tick) -> None:
        self.events.extend(tick.events)
        self._put("tick", (tick, self._params_rev))
        if tick.sim is not None and tick.sim.locked_robots > self._locks_seen:
            # The simulator counts locks; the recording marks each where it happened (beside
            # the tick, not in it: the live frame did not carry it).
            self._locks_seen = tick.sim.locked_robots
            lock = LoopEvent(tick.t_ns, "lock", f"a robot locked ({self._locks_seen} so far)")
            self.record_event(lock)

    def record_params(self, t_ns: int, params: Params, changes: dict[str, float], by: str) -> None:
        self._params_rev += 1
        body = {"rev": self._params_rev, "by": by, "changes": changes, "params": params.as_dict()}
        self._put("params", (t_ns, body))

    def record_event(self, event: LoopEvent) -> None:
        """An event from outside the loop (a bookmark); thread-safe."""
        self.events.append(event)
        self._put("event", event)

    def pending(self) -> int:
        """Records queued and not yet written."""
        return self._queue.qsize()

    def take_alarms(self) -> list[LoopEvent]:
        out: list[LoopEvent] = []
        while self._alarms:
            out.append(self._alarms.popleft())
        return out

    def health(self) -> RecorderHealth:
        status = "closed" if self._finished else "failed" if self.alarm else "recording"
        path = self.path if self.path.exists() else self.part_path
        return RecorderHealth(status, path.name, self.written, self.dropped, self.alarm)

    def close(self, timeout_s: float = 2.0) -> Path:
        """Write what is queued, finish the file (summary and index) and give it its name."""
        if not self._closed:
            self._closed = True
            try:
                self._queue.put(("close", None), timeout=timeout_s)
            except queue.Full:
                self._fail("the recorder could not finish in time: the file stays .part")
            self._thread.join(timeout_s)
        return self.path if self.path.exists() else self.part_path

    def _fail(self, message: str) -> None:
        """Raise the alarm once per cause; the recording stops, the match goes on."""
        if self.alarm == message:
            return
        self.alarm = message
        event = LoopEvent(self._clock_ns(), ALARM, message)
        self.events.append(event)
        self._alarms.append(event)

    # --- the writer thread ---------------------------------------------------------------------

    def _run(self) -> None:
        last_flush = time.monotonic()
        while True:
            try:
                kind, item = self._queue.get(timeout=0.25)
            except queue.Empty:
                kind, item = "idle", None
            if kind == "close":
                break
            if self._writer is None or self.alarm is not None:
                if kind == "tick":
                    self.dropped += 1
                continue
            try:
                self._write(kind, item)
                # Half a second of the match or of the clock: chunks stay small to seek in when
                # ticks come faster than real time (a benchmark, a recovery), and a kill loses
                # little when they come slower.
                match_due = self._log_ns - self._flushed_log_ns >= FLUSH_EVERY_S * 1e9
                if match_due or time.monotonic() - last_flush >= FLUSH_EVERY_S:
                    last_flush = time.monotonic()
                    self._flushed_log_ns = self._log_ns
                    self._writer.flush()  # type: ignore[no-untyped-call]  # mcap: unannotated
                    self._file_still_there()
            except OSError as error:  # a full or lost disk ends the recording, not the match
                self.dropped += 1
                self._fail(f"recording stopped: {_reason(error)}")
            except Exception as error:  # one bad record must not end the recording thread
                self.dropped += 1
                self._fail(f"recording stopped: {type(error).__name__}: {error}")
        self._finish()

    def _file_still_there(self) -> None:
        if not self.part_path.exists():
            self._fail(
                f"recording stopped: {self.part_path.name} was removed (its folder is gone?)"
            )

    def _finish(self) -> None:
        writer, stream = self._writer, self._file
        if writer is None or stream is None:
            self._finished = True
            return
        try:
            if self.alarm is None:
                writer.finish()  # type: ignore[no-untyped-call]  # mcap: unannotated
            stream.close()
            if self.alarm is None:
                self.part_path.replace(self.path)
        except (OSError, ValueError) as error:
            reason = _reason(error) if isinstance(error, OSError) else str(error)
            self._fail(f"could not finish the recording: {reason}; it stays .part (recoverable)")
            with contextlib.suppress(OSError):  # the descriptor is released even so
                stream.close()
        self._finished = True

    def _message(self, topic: str, t_ns: int, body: dict[str, Any]) -> None:
        assert self._writer is not None
        channel = self._channels.get(topic)
        if channel is None:
            channel = self._writer.register_channel(topic, "json", self._grid_schema)
            self._channels[topic] = channel
        self._writer.add_message(channel, log_time=t_ns, data=orjson.dumps(body), publish_time=t_ns)
        self.written += 1

    def _write(self, kind: str, item: Any) -> None:
        if kind == "params":
            t_ns, body = item
            self._message(topics.PARAMS, t_ns, body)
        elif kind == "event":
            # Logged when made (a bookmark may point into the past): the chunks stay in time order.
            self._message(topics.EVENTS, max(item.t_ns, self._log_ns), records.event_body(item))
        elif kind == "tick":
            tick, params_rev = item
            self._tick(tick, params_rev)

    def _tick(self, tick: Tick, params_rev: int) -> None:
        t_ns, seq = tick.t_ns, tick.seq
        self._log_ns = t_ns
        if self._flushed_log_ns < 0:
            self._flushed_log_ns = t_ns
        self._message(topics.TICK, t_ns, records.status_body(tick, params_rev))
        world: dict[str, Any] = {"seq": seq, "world": records.world_body(tick.world)}
        every = self.fields_every_ticks
        slow = every > 0 and seq % every == 0
        if slow and tick.sim is not None and tick.sim.truth is not tick.world:
            # The simulator's truth is shown (at the fields' rate), never planned on: a tenth of a
            # millimetre is exact enough.
            world["truth"] = records.world_body(tick.sim.truth, digits=4)
        self._message(topics.WORLD, t_ns, world)
        if tick.plan is not None:
            plan = {
                "seq": seq,
                "t_ns": t_ns,
                "plan": records.plan_body(tick.plan),
                "memory": records.memory_body(tick.memory),
                # With the world, all a re-plan needs (what-if reads /world and /plan only).
                "params_rev": params_rev,
                "coordination": tick.coordination,
            }
            self._message(topics.PLAN, t_ns, plan)
        if tick.radio_tx:
            self._message(topics.RADIO_TX, t_ns, records.radio_body(tick.radio_tx))
        for event in tick.events:
            self._message(topics.EVENTS, event.t_ns, records.event_body(event, seq))
        self._message(topics.SCENE, t_ns, foxglove.scene_update(t_ns, tick.world, tick.plan))
        if slow:
            self._fields(tick)
        if self._last_stats_ns is None or t_ns - self._last_stats_ns >= 1_000_000_000:
            self._last_stats_ns = t_ns
            stats = {
                "seq": seq,
                "loop_hz": tick.loop_hz,
                "radio": tick.radio.as_dict(),
                "vision": tick.vision.as_dict(),
                "recorder": {"written": self.written, "dropped": self.dropped},
            }
            self._message(topics.STATS, t_ns, stats)

    def _fields(self, tick: Tick) -> None:
        world = tick.world
        if world.ball is None or not world.home:
            return
        fields = (
            tick.fields
            if tick.fields is not None
            else fields_as_planned(world, tick.params, tick.memory)
        )
        # The fields the planner used this tick: kick-to, and each field robot's go-to field of
        # the current mode (replay recomputes any other one exactly).
        grids: list[tuple[str, Any]] = []
        if fields.kick_to is not None:
            grids.append(("kick_to", fields.kick_to.total))
        if tick.plan is None or tick.plan.mode is Mode.ATTACK:
            kind, per_robot = "attack_goto", fields.attack_goto
        else:
            kind, per_robot = "defend_goto", fields.defend_goto
        grids.extend((f"{kind}/{rid}", found.total) for rid, found in sorted(per_robot.items()))
        for key, values in grids:
            self._message(
                topics.field_topic(key), tick.t_ns, foxglove.grid(tick.t_ns, world.field, values)
            )

"""The match recorder: one MCAP file per match with JSON-schema channels (DESIGN.md §7).

A writer thread takes ticks from a bounded queue (a slow disk drops records, counted, and never
stalls the loop), writes zstd chunks and flushes about every second, so a killed process loses
at most about a second. The file is ``match-<time>-<pid>.mcap.part`` while written and renamed
to ``.mcap`` when finished: a ``.part`` file is one a crash left, to be recovered.
"""

from __future__ import annotations

import base64
import os
import queue
import threading
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import orjson
from mcap.writer import CompressionType, Writer

from server import __version__
from server.console import topics
from server.console.ticks import Tick
from server.maps.params import Params
from server.radio.frame import encode, frame_from_plan
from server.snapshot import plan_to_dict, world_to_dict

FLUSH_EVERY_S = 1.0
CHUNK_BYTES = 256 * 1024
"""Larger than a second of a match, so chunks end at the one-second flushes."""
QUEUE_TICKS = 600
PART_SUFFIX = ".part"


class Recorder:
    """Records ticks, parameter changes and events to ``directory``; ``close`` finishes the file."""

    def __init__(self, directory: Path, *, metadata: dict[str, str] | None = None) -> None:
        directory.mkdir(parents=True, exist_ok=True)
        stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
        self.path = directory / f"match-{stamp}-{os.getpid()}.mcap"
        self.part_path = self.path.with_name(self.path.name + PART_SUFFIX)
        self._file = open(self.part_path, "xb")  # noqa: SIM115 (closed by the writer thread)
        self._writer = Writer(self._file, chunk_size=CHUNK_BYTES, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library=f"maps-console {__version__}")
        self._channels: dict[str, int] = {}
        for topic, (name, schema) in topics.SCHEMAS.items():
            schema_id = self._writer.register_schema(name, "jsonschema", orjson.dumps(schema))
            self._channels[topic] = self._writer.register_channel(topic, "json", schema_id)
        info = {
            "started_utc": datetime.now(UTC).isoformat(),
            "started_monotonic_ns": str(time.monotonic_ns()),
            **(metadata or {}),
        }
        self._writer.add_metadata("match", info)
        self._queue: queue.Queue[tuple[str, int, Any]] = queue.Queue(QUEUE_TICKS)
        self.dropped = 0
        self.written = 0
        self._last_stats_ns: int | None = None
        self._closed = False
        self._thread = threading.Thread(target=self._run, name="recorder", daemon=True)
        self._thread.start()

    # --- the loop's side (never blocks) ------------------------------------------------------

    def _put(self, kind: str, t_ns: int, item: Any) -> None:
        if self._closed:
            return
        try:
            self._queue.put_nowait((kind, t_ns, item))
        except queue.Full:
            self.dropped += 1

    def record_tick(self, tick: Tick) -> None:
        self._put("tick", tick.t_ns, tick)

    def record_params(self, t_ns: int, params: Params, changes: dict[str, float], by: str) -> None:
        self._put("params", t_ns, {"by": by, "changes": changes, "params": params.as_dict()})

    def close(self, timeout_s: float = 2.0) -> Path:
        """Write what is queued, finish the file (summary and index) and give it its name."""
        if not self._closed:
            self._closed = True
            self._queue.put(("close", 0, None))
            self._thread.join(timeout_s)
        return self.path if self.path.exists() else self.part_path

    # --- the writer thread ---------------------------------------------------------------------

    def _run(self) -> None:
        last_flush = time.monotonic()
        while True:
            try:
                kind, t_ns, item = self._queue.get(timeout=0.25)
            except queue.Empty:
                kind, t_ns, item = "idle", 0, None
            if kind == "close":
                break
            try:
                self._write(kind, t_ns, item)
                if time.monotonic() - last_flush >= FLUSH_EVERY_S:
                    self._writer.flush()  # type: ignore[no-untyped-call]  # mcap: unannotated
                    last_flush = time.monotonic()
            except (OSError, ValueError):  # a full or lost disk ends the recording, not the match
                self.dropped += 1
        try:
            self._writer.finish()  # type: ignore[no-untyped-call]  # mcap: unannotated
            self._file.close()
            self.part_path.replace(self.path)
        except OSError:
            self._file.close()

    def _message(self, topic: str, t_ns: int, body: dict[str, Any]) -> None:
        self._writer.add_message(
            self._channels[topic], log_time=t_ns, data=orjson.dumps(body), publish_time=t_ns
        )
        self.written += 1

    def _write(self, kind: str, t_ns: int, item: Any) -> None:
        if kind == "params":
            self._message(topics.PARAMS, t_ns, item)
        elif kind == "tick":
            self._tick(item)

    def _tick(self, tick: Tick) -> None:
        world = {"seq": tick.seq, "t_ns": tick.t_ns, **world_to_dict(tick.world)}
        if tick.sim is not None:
            world["truth"] = world_to_dict(tick.sim.truth)
        self._message(topics.WORLD, tick.t_ns, world)
        if tick.plan is not None:
            plan = {"seq": tick.seq, **plan_to_dict(tick.plan), "sent": tick.sent}
            self._message(topics.PLAN, tick.t_ns, {**plan, "state": tick.state.value})
        tx, offered = tick.radio_tx, False
        if not tx and tick.sent and tick.plan is not None:
            # A serial link does not show its bytes: record the frame the loop offered it.
            frame = frame_from_plan(tick.plan, tick.world, seq=tick.seq, t_ms=tick.t_ns // 10**6)
            tx, offered = encode(frame), True
        if tx:
            data = base64.b64encode(tx).decode()
            self._message(
                topics.RADIO_TX, tick.t_ns, {"data": data, "n_bytes": len(tx), "offered": offered}
            )
        for event in tick.events:
            self._message(topics.EVENTS, event.t_ns, event.as_dict())
        if self._last_stats_ns is None or tick.t_ns - self._last_stats_ns >= 1_000_000_000:
            self._last_stats_ns = tick.t_ns
            stats = {
                "seq": tick.seq,
                "loop_hz": tick.loop_hz,
                "timings": {k: v.as_dict() for k, v in tick.timings.items()},
                "radio": tick.radio.as_dict(),
                "vision": tick.vision.as_dict(),
                "recorder_dropped": self.dropped,
            }
            self._message(topics.STATS, tick.t_ns, stats)

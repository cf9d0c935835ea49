"""Recording and replay: bytes on disk per frame, the recorder's cost on the loop, seeking in a
10-minute recording, and what-if over 10 minutes at 60 Hz (issue 12's targets).

A minute of a simulated match is played through the real loop once; a 10-minute recording is
that minute written ten times over (times and sequence numbers moved on), through the real
recorder. Baselines, in the same run: an append to a list (the floor for handing a tick on), a
linear read of the file from its start up to the time asked for (seeking without the index),
and reading the same ticks without planning them (the floor for what-if). What-if runs as the
console runs it: in worker processes, one per core, warm (the first run, which starts them, and
one process alone are reported beside).
"""

from __future__ import annotations

import dataclasses
import random
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import orjson
from mcap.reader import NonSeekingReader

from server.benchmarks.harness import Case
from server.console.clock import ManualClock
from server.console.loop import MatchLoop
from server.console.replay import ReplaySession
from server.console.sim_source import SimSource, sim_radio
from server.console.ticks import Tick
from server.recording import topics, whatif
from server.recording.backlog import Backlog, TickTee
from server.recording.reader import RecordingReader
from server.recording.whatif_pool import WhatIfPool, default_workers
from server.recording.writer import FIELDS_EVERY_TICKS, Recorder
from server.snapshot import world_to_dict

TICK_NS = 16_666_667


def _match(n: int) -> list[Tick]:
    """``n`` ticks of a simulated match in play, through the real loop."""
    sim = SimSource()
    clock = ManualClock(start_ns=1_000_000_000)
    loop = MatchLoop(sim, sim.calibration(), sim_radio(sim), sim=sim, clock=clock)
    ticks = []
    for _ in range(n):
        ticks.append(loop.tick())
        clock.advance(loop.period_ns)
    return ticks


def _shifted(ticks: list[Tick], copies: int) -> list[Tick]:
    span = len(ticks)
    out = []
    for k in range(copies):
        shift_ns = k * span * TICK_NS
        for tick in ticks:
            events = tuple(dataclasses.replace(e, t_ns=e.t_ns + shift_ns) for e in tick.events)
            out.append(
                dataclasses.replace(
                    tick, seq=tick.seq + k * span, t_ns=tick.t_ns + shift_ns, events=events
                )
            )
    return out


def _write(folder: Path, ticks: list[Tick], fields_every: int) -> Path:
    recorder = Recorder(folder, fields_every_ticks=fields_every)
    recorder.record_params(ticks[0].t_ns, ticks[0].params, {}, "start")
    for tick in ticks:
        while recorder.pending() > 400:  # the benchmark feeds faster than a match: wait, never drop
            time.sleep(0.002)
        recorder.record_tick(tick)
    path = recorder.close(timeout_s=120)
    assert recorder.dropped == 0, recorder.dropped
    return path


def _bytes_per_frame(ticks: list[Tick]) -> dict[str, float]:
    out = {}
    for label, every in (
        ("memory_only", 0),
        ("chosen", FIELDS_EVERY_TICKS),
        ("fields_every_frame", 1),
    ):
        with tempfile.TemporaryDirectory() as tmp:
            path = _write(Path(tmp), ticks, every)
            out[label] = path.stat().st_size / len(ticks)
    return out


def _loop_cost(ticks: list[Tick]) -> tuple[float, float]:
    """p99 of the loop's recorder call (backlog + recorder) and of a list append, in us."""
    with tempfile.TemporaryDirectory() as tmp:
        recorder = Recorder(Path(tmp))
        tee = TickTee(Backlog(), recorder)
        costs, floor = [], []
        sink: list[Tick] = []
        for tick in ticks:
            start = time.perf_counter_ns()
            tee.record_tick(tick)
            costs.append((time.perf_counter_ns() - start) / 1e3)
            start = time.perf_counter_ns()
            sink.append(tick)
            floor.append((time.perf_counter_ns() - start) / 1e3)
            time.sleep(0.0005)  # give the writer thread its share, as a 60 Hz loop does
        recorder.close(timeout_s=60)
    return float(np.percentile(costs, 99)), float(np.percentile(floor, 99))


def _linear_seek(path: Path, t_ns: int) -> None:
    with path.open("rb") as stream:
        for _, channel, message in NonSeekingReader(stream).iter_messages(topics=[topics.TICK]):
            if message.log_time >= t_ns and channel.topic == topics.TICK:
                return


def cases(quick: bool) -> list[Case]:
    minute = _match(600 if quick else 3600)
    per_frame = _bytes_per_frame(minute)
    loop_p99_us, append_p99_us = _loop_cost(minute)
    copies = 2 if quick else 10
    long = _shifted(minute, copies)
    rng = random.Random(0)
    with tempfile.TemporaryDirectory() as tmp:
        path = _write(Path(tmp), long, FIELDS_EVERY_TICKS)
        with RecordingReader(path) as reader:
            session = ReplaySession(reader)
            session.keys = ("kick_to",)
            seeks = []
            for _ in range(100 if quick else 400):
                t_ns = rng.randrange(reader.start_ns, reader.end_ns)
                start = time.perf_counter_ns()
                tick = reader.tick_at(t_ns)
                assert tick is not None
                session.frame(tick)
                seeks.append((time.perf_counter_ns() - start) / 1e3)
            linear = []
            for _ in range(3):
                t_ns = rng.randrange(reader.start_ns, reader.end_ns)
                start = time.perf_counter_ns()
                _linear_seek(path, t_ns)
                linear.append((time.perf_counter_ns() - start) / 1e3)
            start = time.perf_counter_ns()
            for _ in reader.plans():
                pass
            read_us = (time.perf_counter_ns() - start) / 1e3
            start = time.perf_counter_ns()
            result = whatif.replan(reader.plans(), reader.params_at, {})
            alone_us = (time.perf_counter_ns() - start) / 1e3
            pool = WhatIfPool(default_workers(live=False))
            try:
                start = time.perf_counter_ns()
                pooled = pool.replan(reader, None, None, {})
                cold_us = (time.perf_counter_ns() - start) / 1e3
                start = time.perf_counter_ns()
                pooled = pool.replan(reader, None, None, {})
                whatif_us = (time.perf_counter_ns() - start) / 1e3
            finally:
                pool.close()
            assert (pooled.planned, pooled.changed) == (result.planned, result.changed)
    naive_bytes = len(orjson.dumps(world_to_dict(minute[-1].world)))
    plans = result.planned
    scale = 36_000 / max(plans, 1)
    return [
        Case(
            "recording bytes per frame, fields 30x16 (as bytes, not us)",
            per_frame["chosen"],
            "JSON of one world snapshot (bytes)",
            float(naive_bytes),
            target_us=3072.0,
            extra={
                "bytes_per_frame_memory_only": round(per_frame["memory_only"], 1),
                "bytes_per_frame_fields_every_frame": round(per_frame["fields_every_frame"], 1),
                "frames": len(minute),
            },
        ),
        Case(
            "recorder cost on the loop per tick (p99)",
            loop_p99_us,
            "list append of the tick (p99)",
            append_p99_us,
            target_us=300.0,
            extra={"ticks": len(minute)},
        ),
        Case(
            f"seek + frame anywhere in a {copies}-minute recording (p99)",
            float(np.percentile(seeks, 99)),
            "linear read from the start to the time (median)",
            statistics.median(linear),
            target_us=50_000.0,
            extra={"seek_p50_us": round(float(np.percentile(seeks, 50)), 1), "seeks": len(seeks)},
        ),
        Case(
            f"what-if over {copies} min at 60 Hz ({plans} plans), read + re-plan, "
            f"{pool.workers} worker processes (warm)",
            whatif_us,
            "reading the same ticks, no planning",
            read_us,
            target_us=5_000_000.0 / scale,
            extra={
                "changed": result.changed,
                "workers": pool.workers,
                "one_process_us": round(alone_us, 1),
                "one_process_per_plan_us": round(alone_us / max(plans, 1), 1),
                "first_run_with_worker_start_us": round(cold_us, 1),
                "projected_36000_plans_s": round(whatif_us * scale / 1e6, 2),
            },
        ),
    ]

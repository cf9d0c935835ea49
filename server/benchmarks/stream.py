"""The live console's speed: frame in to radio frame out, stream encoding, and clients' cost.

Baselines, measured in the same run: a memory copy of the same camera frame (the floor for
touching a frame at all), the naive JSON of world + plan + field (``json.dumps`` of the
snapshot dicts and the grid as a list), and the loop's own rate with no clients.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time

import numpy as np

from server.benchmarks.harness import Case, median_us
from server.benchmarks.live import live_console, loop_hz
from server.console.clock import ManualClock
from server.console.loop import MatchLoop
from server.console.sim_source import SimSource, sim_radio
from server.console.ticks import Tick
from server.console.timings import StageTimings
from server.console.wire import encode_tick
from server.maps.inspect import parse_field_key, select_grid
from server.maps.planner import Planner
from server.radio.frame import encode, frame_from_plan
from server.snapshot import plan_to_dict, world_to_dict
from server.vision.pipeline import VisionPipeline
from server.world import Role

FIELD_KEY = "attack_goto/2"
_CLIENTS_SCRIPT = """
import asyncio, sys, time
import websockets
async def one(url, seconds):
    async with websockets.connect(url) as ws:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            await ws.recv()
async def main(url, n, seconds):
    await asyncio.gather(*(one(url, seconds) for _ in range(n)))
asyncio.run(main(sys.argv[1], int(sys.argv[2]), float(sys.argv[3])))
"""


_SUBSCRIBERS_SCRIPT = """
import asyncio, json, sys, time
import websockets
async def one(url, keys, seconds, ready):
    async with websockets.connect(url) as ws:
        await ws.recv()  # the hello
        await ws.send(json.dumps({"type": "subscribe", "fields": keys}))
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            message = await ws.recv()
            if isinstance(message, str) and '"subscribed"' in message:
                ready.append(len(json.loads(message)["fields"]))
                if len(ready) == int(sys.argv[2]):
                    print(sum(ready), flush=True)
async def main(url, n, keys, seconds):
    ready = []
    await asyncio.gather(*(one(url, keys, seconds, ready) for _ in range(n)))
asyncio.run(main(sys.argv[1], int(sys.argv[2]), json.loads(sys.argv[3]), float(sys.argv[4])))
"""


class _Wanting:
    def publish(self, tick: Tick) -> None:
        return None

    def wanted_fields(self) -> bool:
        return True  # every working field


def _recorded_frames(n: int) -> tuple[SimSource, list[tuple[int, np.ndarray]], list[Tick]]:
    """Frames of a simulated match in play (rendered once), and the ticks the loop made."""
    sim = SimSource()
    clock = ManualClock()
    loop = MatchLoop(
        sim, sim.calibration(), sim_radio(sim), sim=sim, clock=clock, publisher=_Wanting()
    )
    frames: list[tuple[int, np.ndarray]] = []
    ticks: list[Tick] = []
    for _ in range(60):  # past the kick-off hold
        ticks.append(loop.tick())
        clock.advance(loop.period_ns)
    for _ in range(n):
        frame = sim.read()
        assert frame.image is not None
        frames.append((frame.t_ns, frame.image))
        ticks.append(loop.tick())
        clock.advance(loop.period_ns)
    return sim, frames, ticks


def _frame_to_radio_p99_us(
    sim: SimSource, frames: list[tuple[int, np.ndarray]], runs: int
) -> tuple[float, float]:
    """Median over runs of each run's p99 and p50 of vision -> plan -> radio bytes, per frame."""
    pipeline = VisionPipeline(sim.calibration(), initial=sim.truth())
    planner = Planner()
    p99s, p50s = [], []
    for run in range(runs):
        offset_ns = (run + 1) * 100_000_000_000  # each run after a time jump: tracks restart
        samples = []
        for t_ns, image in frames:
            start = time.perf_counter_ns()
            result = pipeline.process(image, offset_ns + t_ns)
            plan = planner.step(result.world)
            encode(frame_from_plan(plan, result.world, seq=run, t_ms=t_ns // 1_000_000))
            samples.append((time.perf_counter_ns() - start) / 1e3)
        p99s.append(float(np.percentile(samples, 99)))
        p50s.append(float(np.percentile(samples, 50)))
    return float(statistics.median(p99s)), float(statistics.median(p50s))


def _loop_rate(seconds: float, clients: int) -> float:
    """The live loop's rate (Hz) on a real server while ``clients`` viewers read the stream."""
    with live_console() as (port, loop):
        viewers = None
        if clients:
            url = f"ws://127.0.0.1:{port}/ws/live"
            # The viewers run in another process, as browsers do: they do not share our GIL.
            viewers = subprocess.Popen(
                [sys.executable, "-c", _CLIENTS_SCRIPT, url, str(clients), str(seconds + 2)]
            )
            time.sleep(1.0)
        rate = loop_hz(loop, seconds)
        if viewers is not None:
            viewers.wait(30)
        return rate


def _plan_p50_with_subscribers(seconds: float, viewers: int) -> tuple[float, int]:
    """The plan stage's p50 (us) on a real server while ``viewers`` viewers, in another process,
    each hold 8 field subscriptions (every kind, every robot); and how many the stream took."""
    with live_console() as (port, loop):
        latest = loop.latest
        assert latest is not None
        ids = [r.id for r in latest.world.home if r.role is not Role.GOALIE][:3]
        keys = ["kick_to", "action_selection"]
        keys += [f"{kind}/{i}" for kind in ("attack_goto", "defend_goto") for i in ids]
        process = None
        taken = 0
        if viewers:
            url = f"ws://127.0.0.1:{port}/ws/live"
            argv = [url, str(viewers), json.dumps(keys[:8]), str(seconds + 3)]
            process = subprocess.Popen(
                [sys.executable, "-c", _SUBSCRIBERS_SCRIPT, *argv],
                stdout=subprocess.PIPE,
                text=True,
            )
            assert process.stdout is not None
            taken = int(process.stdout.readline() or 0)  # every viewer's subscription answered
            time.sleep(0.5)
        loop.timings = StageTimings()  # a fresh window: only ticks with the viewers in it
        time.sleep(seconds)
        p50_us = loop.timings.stats()["plan"].p50_us
        if process is not None:
            process.wait(30)
        return p50_us, taken


def cases(quick: bool) -> list[Case]:
    min_time_s = 0.05 if quick else 0.3
    sim, frames, ticks = _recorded_frames(60 if quick else 240)
    copy_into = np.empty_like(frames[0][1])
    copy_us = median_us(lambda: np.copyto(copy_into, frames[0][1]), min_time_s=min_time_s)
    p99_us, p50_us = _frame_to_radio_p99_us(sim, frames, 2 if quick else 5)

    tick = next(t for t in reversed(ticks) if t.plan is not None and t.fields is not None)
    keys = frozenset({FIELD_KEY})
    message = encode_tick(tick, keys).message((FIELD_KEY,))
    grid = select_grid(tick.fields, parse_field_key(FIELD_KEY))  # type: ignore[arg-type]
    assert grid is not None
    assert tick.plan is not None
    plan = tick.plan

    def naive() -> bytes:
        body = {"world": world_to_dict(tick.world), "plan": plan_to_dict(plan)}
        return json.dumps({**body, "field": grid.tolist()}).encode()

    encode_us = median_us(
        lambda: encode_tick(tick, keys).message((FIELD_KEY,)), min_time_s=min_time_s
    )
    naive_us = median_us(naive, min_time_s=min_time_s)

    seconds = 1.5 if quick else 4.0
    alone_hz = _loop_rate(seconds, 0)
    ten_hz = _loop_rate(seconds, 10)
    plan_alone_us, _ = _plan_p50_with_subscribers(seconds, 0)
    plan_viewed_us, taken = _plan_p50_with_subscribers(seconds, 3)
    alone_period_us = 1e6 / alone_hz if alone_hz else 0.0
    ten_period_us = 1e6 / ten_hz if ten_hz else 0.0
    return [
        Case(
            "loop frame in -> radio frame out 780x580 (p99 per run)",
            p99_us,
            "memcpy of the same frame",
            copy_us,
            target_us=3300.0,
            extra={"p50_us": round(p50_us, 1), "frames_per_run": len(frames)},
        ),
        Case(
            "stream encode world+plan+one 30x16 field",
            encode_us,
            "json.dumps of snapshot dicts + grid list",
            naive_us,
            target_us=35.0,
            extra={"bytes": len(message), "target_bytes": 2048, "naive_bytes": len(naive())},
        ),
        Case(
            "loop period with 10 stream clients at 60 Hz",
            ten_period_us,
            "loop period with no clients",
            alone_period_us,
            target_us=round(alone_period_us * 1.05, 1),
            extra={"rate_hz_10_clients": round(ten_hz, 2), "rate_hz_alone": round(alone_hz, 2)},
        ),
        Case(
            "loop plan stage p50 with 3 viewers asking 8 fields each",
            plan_viewed_us,
            "loop plan stage p50 with no viewers",
            plan_alone_us,
            extra={"subscriptions_taken": taken, "subscriptions_asked": 24},
        ),
    ]

"""The last 30 s of the match in memory, for instant replay during a live match (the file being
written has no index yet), and the fan-out that hands each tick to it and to the recorder."""

from __future__ import annotations

import bisect
import dataclasses
import threading
from collections import deque

from server.console.ticks import LoopEvent, Tick, TickRecorder
from server.maps.params import Params

BACKLOG_NS = 30_000_000_000


class Backlog:
    """Ticks of the last ``span_ns``, oldest first; a frame source for replay (thread-safe)."""

    name = "live"

    def __init__(self, span_ns: int = BACKLOG_NS) -> None:
        self.span_ns = span_ns
        self._ticks: deque[Tick] = deque()
        self._lock = threading.Lock()

    # the recorder's side (the loop's thread)
    def record_tick(self, tick: Tick) -> None:
        # Kept lean, 30 s of ticks being 1,800 of them: the working fields are recomputed when
        # replayed, and the simulator's truth is not in a frame.
        sim = tick.sim
        tick = dataclasses.replace(
            tick,
            fields=None,
            sim=None if sim is None else dataclasses.replace(sim, truth=tick.world),
        )
        with self._lock:
            self._ticks.append(tick)
            while self._ticks and tick.t_ns - self._ticks[0].t_ns > self.span_ns:
                self._ticks.popleft()

    def record_params(self, t_ns: int, params: Params, changes: dict[str, float], by: str) -> None:
        return None

    def take_alarms(self) -> list[LoopEvent]:
        return []

    # replay's side
    def snapshot(self) -> list[Tick]:
        with self._lock:
            return list(self._ticks)

    def _times(self) -> tuple[list[Tick], list[int]]:
        ticks = self.snapshot()
        return ticks, [t.t_ns for t in ticks]

    @property
    def start_ns(self) -> int:
        ticks = self.snapshot()
        return ticks[0].t_ns if ticks else 0

    @property
    def end_ns(self) -> int:
        ticks = self.snapshot()
        return ticks[-1].t_ns if ticks else 0

    def tick_at(self, t_ns: int) -> Tick | None:
        ticks, times = self._times()
        if not ticks:
            return None
        return ticks[max(bisect.bisect_right(times, t_ns) - 1, 0)]

    def tick_after(self, t_ns: int) -> Tick | None:
        ticks, times = self._times()
        k = bisect.bisect_right(times, t_ns)
        return ticks[k] if k < len(ticks) else None

    def tick_before(self, t_ns: int) -> Tick | None:
        ticks, times = self._times()
        k = bisect.bisect_left(times, t_ns) - 1
        return ticks[k] if k >= 0 else None

    def events(self) -> list[LoopEvent]:
        return [event for tick in self.snapshot() for event in tick.events]


class TickTee:
    """Hands every tick to each recorder given (None ones skipped); alarms from all of them."""

    def __init__(self, *recorders: TickRecorder | None) -> None:
        self.recorders = [r for r in recorders if r is not None]

    def record_tick(self, tick: Tick) -> None:
        for recorder in self.recorders:
            recorder.record_tick(tick)

    def record_params(self, t_ns: int, params: Params, changes: dict[str, float], by: str) -> None:
        for recorder in self.recorders:
            recorder.record_params(t_ns, params, changes, by)

    def take_alarms(self) -> list[LoopEvent]:
        return [alarm for recorder in self.recorders for alarm in recorder.take_alarms()]

"""Per-stage timings of the match loop: the last tick's figures and p50/p99 over a window.

Each tick appends one row (one value per stage) to a ring buffer; percentiles are taken over
the buffer in one numpy call, so asking for them every few ticks costs tens of microseconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STAGES: tuple[str, ...] = ("capture", "vision", "plan", "radio", "record", "publish", "total")
WINDOW_TICKS = 600
"""Ten seconds at 60 Hz."""


@dataclass(frozen=True, slots=True)
class StageStats:
    last_us: float
    p50_us: float
    p99_us: float

    def as_dict(self) -> dict[str, float]:
        return {
            "last_us": round(self.last_us, 1),
            "p50_us": round(self.p50_us, 1),
            "p99_us": round(self.p99_us, 1),
        }


class StageTimings:
    """A ring buffer of per-stage durations (microseconds) and tick start times (ns)."""

    def __init__(self, window: int = WINDOW_TICKS) -> None:
        if window < 2:
            raise ValueError(f"the timing window must hold at least 2 ticks, got {window}")
        self._us = np.zeros((window, len(STAGES)), dtype=np.float64)
        self._starts_ns = np.zeros(window, dtype=np.int64)
        self._count = 0

    def add(self, start_ns: int, durations_us: dict[str, float]) -> None:
        row = self._count % self._us.shape[0]
        self._us[row] = [durations_us.get(stage, 0.0) for stage in STAGES]
        self._starts_ns[row] = start_ns
        self._count += 1

    @property
    def count(self) -> int:
        return self._count

    def stats(self) -> dict[str, StageStats]:
        n = min(self._count, self._us.shape[0])
        if n == 0:
            return {stage: StageStats(0.0, 0.0, 0.0) for stage in STAGES}
        last = self._us[(self._count - 1) % self._us.shape[0]]
        p50, p99 = np.percentile(self._us[:n], [50, 99], axis=0)
        return {
            stage: StageStats(float(last[i]), float(p50[i]), float(p99[i]))
            for i, stage in enumerate(STAGES)
        }

    def rate_hz(self) -> float:
        """Ticks per second over the window (0 until two ticks were seen)."""
        n = min(self._count, self._starts_ns.shape[0])
        if n < 2:
            return 0.0
        newest = int(self._starts_ns[(self._count - 1) % self._starts_ns.shape[0]])
        oldest = (
            int(self._starts_ns[self._count % self._starts_ns.shape[0]])
            if (self._count > self._starts_ns.shape[0])
            else int(self._starts_ns[0])
        )
        span_ns = newest - oldest
        return (n - 1) * 1e9 / span_ns if span_ns > 0 else 0.0

"""Clocks for the match loop: the monotonic one it runs on, and a manual one that makes loop tests
deterministic (STYLE.md 3: small interfaces for time)."""

from __future__ import annotations

import threading
import time
from typing import Protocol


class Clock(Protocol):
    """The loop's time: a monotonic clock in production, a manual one in tests."""

    def now_ns(self) -> int: ...
    def wait_until(self, t_ns: int, stop: threading.Event) -> None:
        """Return at ``t_ns`` or as soon as ``stop`` is set."""
        ...


class MonotonicClock:
    def now_ns(self) -> int:
        return time.monotonic_ns()

    def wait_until(self, t_ns: int, stop: threading.Event) -> None:
        delay_ns = t_ns - time.monotonic_ns()
        if delay_ns > 0:
            stop.wait(delay_ns / 1e9)


class ManualClock:
    """Time moves only when told; ``wait_until`` jumps to the deadline."""

    def __init__(self, start_ns: int = 0) -> None:
        self.t_ns = start_ns

    def now_ns(self) -> int:
        return self.t_ns

    def advance(self, dt_ns: int) -> None:
        self.t_ns += dt_ns

    def wait_until(self, t_ns: int, stop: threading.Event) -> None:
        self.t_ns = max(self.t_ns, t_ns)

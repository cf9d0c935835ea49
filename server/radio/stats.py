"""Radio link statistics: counters and sliding-window rates, with a frozen snapshot to show.

Updated from a link's sender thread and read from the console loop, so every method holds a lock.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

DEFAULT_WINDOW_NS = 2_000_000_000


@dataclass(frozen=True, slots=True)
class RadioStats:
    """One look at a link: what went on the wire and what went wrong."""

    port: str
    link_up: bool
    """The port is open and the last write went out (a stalled receiver is not up)."""
    frames_sent: int
    bytes_sent: int
    halt_frames_sent: int
    frames_per_s: float
    bytes_per_s: float
    dropped_stale: int
    """Plans replaced by a newer one before the wire was free (never queued)."""
    write_errors: int
    bad_plans: int
    """Plans that could not be put in a frame (a planner bug); the link carried on."""
    reconnects: int
    last_error: str | None
    """Why the link is not up, or the last bad plan; cleared once bytes reach the wire again."""
    stalled: bool = False
    """Writes time out: the port is open but nothing takes the bytes (a stuck receiver)."""
    write_timeouts: int = 0

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


class StatsRecorder:
    """Thread-safe counters behind ``RadioStats``; rates over the last ``window_ns``."""

    def __init__(
        self,
        port: str,
        *,
        clock_ns: Callable[[], int] = time.monotonic_ns,
        window_ns: int = DEFAULT_WINDOW_NS,
    ) -> None:
        if window_ns <= 0:
            raise ValueError(f"window_ns must be positive, got {window_ns}")
        self._port = port
        self._clock_ns = clock_ns
        self._window_ns = window_ns
        self._lock = threading.Lock()
        self._recent: deque[tuple[int, int]] = deque()
        self._first_send_ns: int | None = None
        self._link_up = False
        self._stalled = False
        self._wire_error = False  # last_error says why the wire failed (cleared on recovery)
        self._timeouts = 0
        self._frames = self._bytes = self._halts = 0
        self._dropped = self._write_errors = self._reconnects = self._bad_plans = 0
        self._last_error: str | None = None

    def sent(self, n_bytes: int, *, halt: bool = False) -> None:
        now_ns = self._clock_ns()
        with self._lock:
            self._frames += 1
            self._bytes += n_bytes
            self._stalled = False
            if self._wire_error:
                self._last_error, self._wire_error = None, False
            self._halts += int(halt)
            self._recent.append((now_ns, n_bytes))
            if self._first_send_ns is None:
                self._first_send_ns = now_ns
            self._trim(now_ns)

    def dropped_stale(self, count: int = 1) -> None:
        with self._lock:
            self._dropped += count

    def write_error(self, message: str) -> None:
        with self._lock:
            self._write_errors += 1
            self._last_error, self._wire_error = message, True
            self._link_up = False

    def write_stalled(self, message: str) -> None:
        """A write timed out with the port still open: down until a write goes out again."""
        with self._lock:
            self._timeouts += 1
            self._stalled = True
            self._last_error, self._wire_error = message, True

    def bad_plan(self, message: str) -> None:
        with self._lock:
            self._bad_plans += 1
            self._last_error, self._wire_error = message, False

    def link_up(self, *, reconnect: bool) -> None:
        with self._lock:
            self._link_up = True
            self._reconnects += int(reconnect)

    def link_down(self, message: str) -> None:
        with self._lock:
            self._link_up = False
            self._last_error, self._wire_error = message, True

    def snapshot(self) -> RadioStats:
        now_ns = self._clock_ns()
        with self._lock:
            self._trim(now_ns)
            span_ns = self._window_ns
            if self._first_send_ns is not None:
                # Early on the window is not full yet; divide by the time actually covered.
                span_ns = max(min(span_ns, now_ns - self._first_send_ns), 1)
            span_s = span_ns / 1e9
            return RadioStats(
                port=self._port,
                link_up=self._link_up and not self._stalled,
                frames_sent=self._frames,
                bytes_sent=self._bytes,
                halt_frames_sent=self._halts,
                frames_per_s=len(self._recent) / span_s,
                bytes_per_s=sum(n for _, n in self._recent) / span_s,
                dropped_stale=self._dropped,
                write_errors=self._write_errors,
                bad_plans=self._bad_plans,
                reconnects=self._reconnects,
                last_error=self._last_error,
                stalled=self._stalled,
                write_timeouts=self._timeouts,
            )

    def _trim(self, now_ns: int) -> None:
        while self._recent and self._recent[0][0] <= now_ns - self._window_ns:
            self._recent.popleft()

"""A ticking thread with a request queue: the machinery under the match loop.

``tick`` runs in its own thread at a fixed period (or as fast as an unpaced source gives frames),
and never bursts to catch up after falling behind; other threads' requests (``call``) run in that
thread at the start of the next tick, so the ticking state is only ever touched by one thread.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

from server.console.clock import Clock


class Ticker:
    """Subclasses define ``tick`` and ``tick_failed``; ``paced`` says whether to keep the period."""

    clock: Clock
    period_ns: int

    def __init__(self) -> None:
        self._pending: deque[tuple[Callable[[], Any], Future[Any]]] = deque()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def tick(self) -> object:
        raise NotImplementedError

    def tick_failed(self, error: Exception) -> None:
        """A tick raised: the thread goes on; say so and make it safe."""
        raise NotImplementedError

    @property
    def paced(self) -> bool:
        return True

    def call(self, fn: Callable[[], Any]) -> Future[Any]:
        """Run ``fn`` in the ticking thread at the start of the next tick; its result or error
        comes back through the future."""
        future: Future[Any] = Future()
        with self._lock:
            self._pending.append((fn, future))
        return future

    def run_pending(self) -> None:
        with self._lock:
            pending, self._pending = self._pending, deque()
        for fn, future in pending:
            try:
                future.set_result(fn())
            except Exception as error:
                future.set_exception(error)

    def start_thread(self, name: str = "match loop") -> None:
        if self._thread is not None:
            return
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def stop_thread(self, timeout_s: float = 2.0) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
            self._thread = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _run(self) -> None:
        next_ns = self.clock.now_ns()
        while not self._stop.is_set():
            try:
                self.tick()
            except Exception as error:  # the thread must outlive any one bad tick
                self.tick_failed(error)
            now_ns = self.clock.now_ns()
            if not self.paced:
                next_ns = now_ns
                continue
            next_ns += self.period_ns
            if next_ns < now_ns - self.period_ns:  # fell behind: do not burst to catch up
                next_ns = now_ns
            self.clock.wait_until(next_ns, self._stop)

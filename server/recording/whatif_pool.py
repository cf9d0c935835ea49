"""What-if over a long range in worker processes: the range cut into time slices (a few per
worker), each re-planned by ``whatif.replan`` from the file in a worker, the answers merged in
order (the same answer as one process gives: each tick is re-planned from its own recorded
memory, so slices are independent).

Re-planning is CPU-bound Python and numba, so threads would share one core; processes use them
all. The workers are spawned (never forked from a server with threads) on the first long range
and kept warm, their kernels compiled once; a short range is re-planned in the caller's thread.
"""

from __future__ import annotations

import itertools
import multiprocessing
import os
import threading
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from server.recording import whatif
from server.recording.reader import RecordingReader

SLICE_MIN_NS = 30_000_000_000
"""A range shorter than this per worker (30 s, 1800 plans) is not worth a round trip."""

SLICES_PER_WORKER = 4
"""More slices than workers: a worker slowed by a busy core takes fewer, none waits long for it."""

_readers: dict[tuple[str, int, int], RecordingReader] = {}
"""A worker's open readers, by path, size and modification time."""


def _warm() -> None:
    from server.maps.planner import warm_up  # noqa: PLC0415  (in the worker, once)

    warm_up()


def _replan_slice(path: str, lo: int, hi: int, overrides: dict[str, float]) -> whatif.WhatIf:
    stat = os.stat(path)
    key = (path, stat.st_size, stat.st_mtime_ns)
    reader = _readers.get(key)
    if reader is None:
        for old in _readers.values():
            old.close()
        _readers.clear()
        reader = _readers[key] = RecordingReader(Path(path))
    return whatif.replan(reader.plans(lo, hi), reader.params_at, overrides)


def default_workers(*, live: bool) -> int:
    """Every core in review; one left to the match loop when a match is live."""
    return max(1, (os.cpu_count() or 1) - (1 if live else 0))


class WhatIfPool:
    def __init__(self, workers: int, *, slice_min_ns: int = SLICE_MIN_NS) -> None:
        self.workers = workers
        self.slice_min_ns = slice_min_ns
        self._lock = threading.Lock()
        self._pool: ProcessPoolExecutor | None = None
        self._closed = False

    @property
    def started(self) -> bool:
        """Whether the workers were started (by a long range)."""
        return self._pool is not None

    def _executor(self) -> ProcessPoolExecutor | None:
        with self._lock:
            if self._pool is None and not self._closed:
                self._pool = ProcessPoolExecutor(
                    self.workers, mp_context=multiprocessing.get_context("spawn"), initializer=_warm
                )
            return self._pool

    def replan(
        self, reader: RecordingReader, lo: int | None, hi: int | None, overrides: dict[str, float]
    ) -> whatif.WhatIf:
        """``whatif.replan`` over [lo, hi] of ``reader``'s file, in slices when it is long."""
        start = reader.start_ns if lo is None else max(lo, reader.start_ns)
        end = reader.end_ns if hi is None else min(hi, reader.end_ns)
        slices = min(SLICES_PER_WORKER * self.workers, max(1, (end - start) // self.slice_min_ns))
        pool = self._executor() if slices > 1 and self.workers > 1 else None
        if pool is None:
            return whatif.replan(reader.plans(lo, hi), reader.params_at, overrides)
        bounds = [start + (end + 1 - start) * k // slices for k in range(slices + 1)]
        futures = [
            pool.submit(_replan_slice, str(reader.path), a, b - 1, overrides)
            for a, b in itertools.pairwise(bounds)
        ]
        return whatif.merged(future.result() for future in futures)

    def close(self) -> None:
        with self._lock:
            self._closed = True
            pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)

"""A tune started from the console: one run at a time in a thread of its own, its trials readable
while they come (``GET /api/tune``), stoppable, and its best weights saved as a dashboard preset.
"""

from __future__ import annotations

import os
import threading
from pathlib import Path
from typing import Any

from server.console.presets import PresetStore
from server.tune.backends import Backend, BackendClosedError, LocalPool, OnLost
from server.tune.runner import execute
from server.tune.search import TuneConfig, Tuner, compact


def _phase(done: int, budget: int) -> str:
    """Every trial told: what is left is the held-out re-score of the best and the defaults."""
    return "holdout" if done >= budget else "search"


class TuneBusyError(RuntimeError):
    """A tune is already running."""


class _StoppedError(Exception):
    pass


class TuneService:
    """The console's tuning runs; the journals go to ``folder``, the presets to ``presets``."""

    def __init__(self, presets: PresetStore, folder: Path = Path("tuning")) -> None:
        self.presets = presets
        self.folder = folder
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._backend: Backend | None = None
        self._status: dict[str, Any] = {"state": "idle", "trials": []}

    def start(self, config: TuneConfig, workers: int | None, preset: str) -> dict[str, Any]:
        with self._lock:
            if self._thread is not None and self._thread.is_alive():
                raise TuneBusyError("a tune is already running; stop it first")
            self._stop.clear()
            self._status = {
                "state": "running",
                "phase": "search",
                "config": config.describe(),
                "budget": config.budget,
                "done": 0,
                "objective": config.objective,
                "profile": config.profile,
                "holdout_seeds": list(config.holdout_seeds),
                "top": config.top,
                "trials": [],
                "defaults": None,
                "holdout": [],
                "best": None,
                "preset": None,
                "error": None,
            }
            self._thread = threading.Thread(
                target=self._run, args=(config, workers, preset), name="tune", daemon=True
            )
            self._thread.start()
        return self.status()

    def _run(self, config: TuneConfig, workers: int | None, preset: str) -> None:
        slots = workers or os.cpu_count() or 1

        def make(on_lost: OnLost) -> Backend:
            with self._lock:  # a stop either sees this pool or is seen here
                if self._stop.is_set():
                    raise _StoppedError
                self._backend = LocalPool(slots, on_lost)
                return self._backend

        def on_start(tuner: Tuner) -> None:
            with self._lock:
                self._status["done"] = tuner.resumed
                self._status["phase"] = _phase(tuner.resumed, config.budget)

        def on_result(record: dict[str, Any]) -> None:
            with self._lock:
                self._status["trials"].append(compact(record))
                self._status["done"] += 1
                self._status["phase"] = _phase(self._status["done"], config.budget)
            if self._stop.is_set():
                raise _StoppedError

        out = self.folder / f"{preset}.jsonl"
        try:
            summary = execute(
                config, make, out, self.presets, preset, on_start=on_start, on_result=on_result
            )
        except (_StoppedError, BackendClosedError):
            self._finish(state="stopped")
        except Exception as error:  # the run's end, reported to whoever polls
            if self._stop.is_set():  # ended under it by close(): not a failure of the run
                self._finish(state="stopped")
            else:
                self._finish(state="failed", error=f"{type(error).__name__}: {error}")
        else:
            self._finish(
                state="done",
                trials=summary["trials"],
                best=summary["best"],
                preset=preset if summary["preset"] else None,
                defaults=summary["defaults"],
                holdout=summary["holdout"],
            )

    def _finish(self, **changes: Any) -> None:
        with self._lock:
            self._status.update(changes, phase=None)

    def status(self) -> dict[str, Any]:
        with self._lock:
            return {**self._status, "trials": list(self._status["trials"])}

    def stop(self, timeout_s: float = 2.0) -> dict[str, Any]:
        """End the running tune now: its workers are killed, the trials that finished stay in its
        journal (``maps-console tune`` with the same options resumes it)."""
        with self._lock:
            self._stop.set()
            backend, self._backend = self._backend, None
        if backend is not None:
            backend.close(kill=True)
        if self._thread is not None:
            self._thread.join(timeout_s)
        return self.status()

    def close(self) -> None:
        """The console is shutting down: a running tune ends with it."""
        self.stop(timeout_s=10.0)

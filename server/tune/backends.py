"""Where jobs run: a local process pool, or Ray. Both take jobs, run ``slots`` at a time, and hand
back each finished job; a job whose worker died is run again (up to ``MAX_ATTEMPTS``).

The local pool is one single-process executor per slot, so a dead worker breaks only its own
slot and loses only the job it was running; the others run on. Workers start with "spawn": a
forked child of a process with threads (numba, tqdm, Ray) can deadlock.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import signal
import socket
from collections import deque
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol

from server.tune.jobs import Job, run_job, warm_up

MAX_ATTEMPTS = 3

Outcome = dict[str, Any]
"""``run_job``'s result, plus ``attempts``; a job lost more than MAX_ATTEMPTS times gets an
``error`` saying so."""
OnLost = Callable[[Job, int, str], None]
"""Called with the job, the attempt that was lost, and why."""


class BackendError(RuntimeError):
    """A backend that cannot start (Ray missing or unreachable); the message names the problem."""


class BackendClosedError(RuntimeError):
    """The backend was closed while a job was waited for."""


class Backend(Protocol):
    slots: int

    def submit(self, job: Job) -> None: ...
    def next_done(self) -> tuple[Job, Outcome]: ...
    def close(self, *, kill: bool = False) -> None: ...


def _init_worker() -> None:
    # Ctrl-C reaches the whole process group: the driver handles it and ends the workers.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # Load the planner's compiled kernels once per process, before its first job, so no trial's
    # time includes them (a worker lives for the whole run: this is paid once per slot).
    warm_up()


class LocalPool:
    """``slots`` worker processes on this machine."""

    def __init__(self, slots: int, on_lost: OnLost, fn: Callable[[Job], Outcome] = run_job):
        self.slots = slots
        self._on_lost = on_lost
        self._fn = fn
        self._context = multiprocessing.get_context("spawn")
        self._executors: list[ProcessPoolExecutor | None] = [None] * slots
        self._running: dict[Future[Outcome], tuple[int, Job]] = {}
        self._queue: deque[Job] = deque()
        self._attempts: dict[str, int] = {}
        self._closed = False

    def _executor(self, slot: int) -> ProcessPoolExecutor:
        executor = self._executors[slot]
        if executor is None:
            executor = ProcessPoolExecutor(1, mp_context=self._context, initializer=_init_worker)
            self._executors[slot] = executor
        return executor

    def _fill(self) -> None:
        if self._closed:
            return
        busy = {slot for slot, _ in self._running.values()}
        for slot in range(self.slots):
            if not self._queue:
                return
            if slot in busy:
                continue
            job = self._queue.popleft()
            try:
                future = self._executor(slot).submit(self._fn, job)
            except BrokenProcessPool:  # its worker died while idle: nothing was lost
                self._replace(slot)
                future = self._executor(slot).submit(self._fn, job)
            self._attempts[job.key] = self._attempts.get(job.key, 0) + 1
            self._running[future] = (slot, job)

    def _replace(self, slot: int) -> None:
        executor = self._executors[slot]
        if executor is not None:
            executor.shutdown(wait=False, cancel_futures=True)
        self._executors[slot] = None

    def submit(self, job: Job) -> None:
        self._queue.append(job)
        self._fill()

    def next_done(self) -> tuple[Job, Outcome]:
        while True:
            self._fill()
            if not self._running:
                raise RuntimeError("next_done with no job submitted")
            done, _ = wait(list(self._running), return_when=FIRST_COMPLETED)
            if self._closed:  # closed from another thread: its workers were ended on purpose
                raise BackendClosedError("the pool was closed")
            future = next(iter(done))
            slot, job = self._running.pop(future)
            attempt = self._attempts[job.key]
            error = future.exception()
            if isinstance(error, BrokenProcessPool):
                self._replace(slot)
                self._on_lost(job, attempt, "its worker process died")
                if attempt >= MAX_ATTEMPTS:
                    self._fill()
                    return job, _given_up(attempt)
                self._queue.appendleft(job)
                continue
            self._fill()  # a queued job starts on the free slot before the driver's bookkeeping
            if error is not None:  # the job could not even be sent or returned (pickling)
                return job, {"error": f"{type(error).__name__}: {error}", "attempts": attempt}
            return job, {**future.result(), "attempts": attempt}

    def close(self, *, kill: bool = False) -> None:
        self._closed = True
        for executor in list(self._executors):
            if executor is None:
                continue
            processes = list((executor._processes or {}).values())  # None once shut down
            executor.shutdown(wait=not kill, cancel_futures=True)
            if kill:
                for process in processes:
                    process.kill()
                    process.join(5)
        self._executors = [None] * self.slots
        self._running.clear()


def _given_up(attempts: int) -> Outcome:
    return {"error": f"worker lost {attempts} times", "attempts": attempts}


def _check_reachable(address: str) -> None:
    """Fail fast, with one line, on a host:port nobody listens on (Ray would retry for long)."""
    if address == "auto" or "://" in address:
        return
    host, sep, port = address.rpartition(":")
    if not sep or not port.isdigit():
        raise BackendError(f"--ray {address!r}: expected HOST:PORT, 'auto' or 'local'")
    try:
        socket.create_connection((host, int(port)), timeout=3.0).close()
    except OSError as error:
        raise BackendError(f"cannot reach Ray at {address} ({error.strerror or error})") from None


class RayPool:
    """Jobs as Ray tasks, ``slots`` at a time, on a local instance or an existing cluster.

    Ray's own task retries are off: the pool retries a job whose worker died itself, so both
    backends count and report lost attempts the same way.
    """

    def __init__(self, address: str, slots: int | None, on_lost: OnLost):
        try:
            import ray  # noqa: PLC0415 (an optional extra)
        except ImportError:
            raise BackendError("Ray is not installed: pip install '.[ray]'") from None
        self._ray: Any = ray
        # No usage reports from a console that only talks to its own cluster.
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        self._started_here = not ray.is_initialized()
        if self._started_here:
            options: dict[str, Any] = {
                "include_dashboard": False,
                "log_to_driver": False,
                "logging_level": logging.WARNING,
            }
            if address == "local":
                options["num_cpus"] = slots or os.cpu_count() or 1
            else:
                _check_reachable(address)
                options["address"] = address
            try:
                ray.init(**options)
            except Exception as error:
                raise BackendError(f"cannot start Ray at {address}: {error}") from None
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.slots = slots or cpus
        self._remote = ray.remote(num_cpus=1, max_retries=0)(run_job)
        self._on_lost = on_lost
        self._queue: deque[Job] = deque()
        self._running: dict[Any, Job] = {}
        self._attempts: dict[str, int] = {}

    def _fill(self) -> None:
        while self._queue and len(self._running) < self.slots:
            job = self._queue.popleft()
            self._attempts[job.key] = self._attempts.get(job.key, 0) + 1
            self._running[self._remote.remote(job)] = job

    def submit(self, job: Job) -> None:
        self._queue.append(job)
        self._fill()

    def next_done(self) -> tuple[Job, Outcome]:
        exceptions = self._ray.exceptions
        while True:
            self._fill()
            if not self._running:
                raise RuntimeError("next_done with no job submitted")
            done, _ = self._ray.wait(list(self._running), num_returns=1)
            job = self._running.pop(done[0])
            attempt = self._attempts[job.key]
            self._fill()
            try:
                return job, {**self._ray.get(done[0]), "attempts": attempt}
            except (exceptions.WorkerCrashedError, exceptions.NodeDiedError) as error:
                self._on_lost(job, attempt, type(error).__name__)
            except exceptions.RayError as error:
                return job, {"error": f"{type(error).__name__}: {error}", "attempts": attempt}
            if attempt >= MAX_ATTEMPTS:
                return job, _given_up(attempt)
            self._queue.appendleft(job)

    def close(self, *, kill: bool = False) -> None:
        for ref in self._running:
            self._ray.cancel(ref, force=True)
        self._running.clear()
        if self._started_here:
            self._ray.shutdown()

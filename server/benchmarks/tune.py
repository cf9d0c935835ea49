"""Tuning throughput: simulated match-minutes per wall second with 1 and 2 workers, on the local
pool and on a local Ray instance, and Ray's overhead per trial.

Each scaling case is the wall time per simulated match-minute of the same jobs on 2 workers,
beside the same jobs on 1 worker in the same run; the target is a speed-up of at least 1.8
(ratio <= 1/1.8). Ray's overhead is the round trip of an empty job through Ray, beside one
one-minute session played in this process (target: at most 5 %). Workers are started and
warmed before the clock runs: start-up is paid once per run, not per trial.

Beside each round the machine's own ceiling is measured: the same count of pure-Python busy
loops on 1 and on 2 plain processes (``machine_speedup``). A pool whose speed-up matches it
serialises nothing; the 1.8 target can only show where the ceiling is near 2 (free cores).
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import statistics
import time
from concurrent.futures import ProcessPoolExecutor

from server.benchmarks.harness import Case
from server.tune.backends import Backend, LocalPool, RayPool
from server.tune.jobs import Job, run_job

SPEEDUP_TARGET = 1.8
OVERHEAD_TARGET = 0.05


def _job(key: str, minutes: float, seeds: tuple[int, ...] = (0,)) -> Job:
    return Job(key, {}, ("chaser",), seeds, minutes)


def _no_loss(job: Job, attempt: int, why: str) -> None:
    raise RuntimeError(f"a worker died during the benchmark ({job.key}: {why})")


def _drain(backend: Backend, jobs: list[Job]) -> tuple[float, float]:
    """Wall seconds to run every job, and the CPU seconds the jobs themselves used."""
    start = time.perf_counter()
    for job in jobs:
        backend.submit(job)
    cpu_s = 0.0
    for _ in jobs:
        _, outcome = backend.next_done()
        if "error" in outcome:
            raise RuntimeError(outcome["error"])
        cpu_s += outcome.get("cpu_s", 0.0)
    return time.perf_counter() - start, cpu_s


class _Timing:
    """Wall time per simulated match-minute of one backend over rounds, and the share of its
    slots' cores its jobs were on CPU (below 1: other processes took the cores)."""

    def __init__(self, backend: Backend) -> None:
        self.backend = backend
        self.per_minute_us: list[float] = []
        self.core_share: list[float] = []
        self.ceiling: list[float] = []
        """The machine's 1-to-2-process speed-up in the same rounds (``_Ceiling``)."""
        _drain(backend, [_job(f"warm-{i}", 0.05) for i in range(backend.slots)])

    def round(self, number: int, jobs: int, minutes: float) -> None:
        batch = [_job(f"r{number}-job-{i}", minutes, (i,)) for i in range(jobs)]
        wall_s, cpu_s = _drain(self.backend, batch)
        self.per_minute_us.append(wall_s / (jobs * minutes) * 1e6)
        self.core_share.append(cpu_s / (wall_s * self.backend.slots))


SPIN_LOOPS = 3_000_000
"""A busy loop of about a quarter of a second on one quiet core."""


def _spin(loops: int) -> int:
    total = 0
    for i in range(loops):
        total += i & 7
    return total


class _Ceiling:
    """The machine's own 1-to-2-process speed-up on the same count of busy loops: what any
    pool could reach at this moment."""

    def __init__(self) -> None:
        context = multiprocessing.get_context("spawn")
        self._pools = [ProcessPoolExecutor(n, mp_context=context) for n in (1, 2)]
        for pool in self._pools:  # both processes started before the clock runs
            list(pool.map(_spin, [1000] * 2))
        self.speedups: list[float] = []

    def round(self, jobs: int) -> None:
        walls = []
        for pool in self._pools:
            start = time.perf_counter()
            list(pool.map(_spin, [SPIN_LOOPS] * jobs))
            walls.append(time.perf_counter() - start)
        self.speedups.append(walls[0] / walls[1])

    def close(self) -> None:
        for pool in self._pools:
            pool.shutdown()


def _alternate(one: Backend, two: Backend, rounds: int, jobs: int, minutes: float) -> list[_Timing]:
    """The same jobs on 1 and on 2 workers, round after round in turn, so a change of the
    machine's load over the run falls on both alike (and on the ceiling, measured between);
    the medians are compared."""
    timings = [_Timing(one), _Timing(two)]
    ceiling = _Ceiling()
    try:
        for number in range(rounds):
            for timing in timings:
                timing.round(number, jobs, minutes)
            ceiling.round(jobs)
    finally:
        ceiling.close()
    timings[1].ceiling = ceiling.speedups
    return timings


def _scaling_case(name: str, one: _Timing, two: _Timing) -> Case:
    one_us = statistics.median(one.per_minute_us)
    two_us = statistics.median(two.per_minute_us)
    ceiling = statistics.median(two.ceiling)
    return Case(
        name=f"tune {name}: 2 workers, per simulated match-minute",
        median_us=two_us,
        baseline=f"the same jobs on 1 worker ({name})",
        baseline_median_us=one_us,
        target_us=one_us / SPEEDUP_TARGET,
        extra={
            "speedup": round(one_us / two_us, 3),
            "target_speedup": SPEEDUP_TARGET,
            "match_minutes_per_s_1": round(1e6 / one_us, 2),
            "match_minutes_per_s_2": round(1e6 / two_us, 2),
            "rounds_speedup": [
                round(a / b, 3) for a, b in zip(one.per_minute_us, two.per_minute_us, strict=True)
            ],
            "core_share_1": round(statistics.median(one.core_share), 3),
            "core_share_2": round(statistics.median(two.core_share), 3),
            "machine_speedup": round(ceiling, 3),
            "speedup_of_ceiling": round(one_us / two_us / ceiling, 3),
            "load_average": [round(x, 2) for x in os.getloadavg()],
        },
    )


def _local(rounds: int, jobs: int, minutes: float) -> Case:
    one, two = LocalPool(1, _no_loss), LocalPool(2, _no_loss)
    try:
        return _scaling_case("local pool", *_alternate(one, two, rounds, jobs, minutes))
    finally:
        one.close()
        two.close()


def _ray_cases(rounds: int, jobs: int, minutes: float, trips: int) -> list[Case]:
    try:
        import ray  # noqa: PLC0415 (an optional extra)
    except ImportError:
        return []
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ray.init(
        num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING
    )
    try:
        one, two = RayPool("local", 1, _no_loss), RayPool("local", 2, _no_loss)
        timings = _alternate(one, two, rounds, jobs, minutes)
        pool = RayPool("local", 1, _no_loss)
        _drain(pool, [_job("warm", 0.05)])
        round_trips = [_drain(pool, [_job(f"empty-{i}", minutes, ())])[0] for i in range(trips)]
    finally:
        ray.shutdown()
    session_s = _session_s()
    trip_us = statistics.median(round_trips) * 1e6
    overhead = Case(
        name="tune ray: overhead per trial (empty job's round trip)",
        median_us=trip_us,
        baseline="one one-minute session, in this process",
        baseline_median_us=session_s * 1e6,
        target_us=OVERHEAD_TARGET * session_s * 1e6,
        extra={"overhead_pct": round(100 * trip_us / (session_s * 1e6), 2)},
    )
    return [_scaling_case("ray local", *timings), overhead]


def _session_s() -> float:
    run_job(_job("warm", 0.05))
    samples = []
    for seed in range(3):
        start = time.perf_counter()
        run_job(_job("minute", 1.0, (seed,)))
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def cases(quick: bool) -> list[Case]:
    rounds, jobs, minutes, trips = (1, 4, 0.25, 5) if quick else (3, 6, 1.0, 20)
    return [_local(rounds, jobs, minutes), *_ray_cases(rounds, jobs, minutes, trips)]

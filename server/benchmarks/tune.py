"""Tuning throughput: simulated match-minutes per wall second with 1 and 2 workers, on the local
pool and on a local Ray instance, and Ray's overhead per trial.

Each scaling case is the wall time per simulated match-minute of the same jobs on 2 workers,
beside the same jobs on 1 worker in the same run; the target is a speed-up of at least 1.8
(ratio <= 1/1.8). Ray's overhead is the round trip of an empty job through Ray, beside one
one-minute session played in this process (target: at most 5 %). Workers are started and
warmed before the clock runs: start-up is paid once per run, not per trial.
"""

from __future__ import annotations

import logging
import os
import statistics
import time

from server.benchmarks.harness import Case
from server.tune.backends import Backend, LocalPool, RayPool
from server.tune.jobs import Job, run_job

SPEEDUP_TARGET = 1.8
OVERHEAD_TARGET = 0.05


def _job(key: str, minutes: float, seeds: tuple[int, ...] = (0,)) -> Job:
    return Job(key, {}, ("chaser",), seeds, minutes)


def _no_loss(job: Job, attempt: int, why: str) -> None:
    raise RuntimeError(f"a worker died during the benchmark ({job.key}: {why})")


def _drain(backend: Backend, jobs: list[Job]) -> float:
    """Wall seconds to run every job."""
    start = time.perf_counter()
    for job in jobs:
        backend.submit(job)
    for _ in jobs:
        _, outcome = backend.next_done()
        if "error" in outcome:
            raise RuntimeError(outcome["error"])
    return time.perf_counter() - start


def _per_minute_us(backend: Backend, jobs: int, minutes: float) -> float:
    _drain(backend, [_job(f"warm-{i}", 0.05) for i in range(backend.slots)])
    batch = [_job(f"job-{i}", minutes, (i,)) for i in range(jobs)]
    return _drain(backend, batch) / (jobs * minutes) * 1e6


def _scaling_case(name: str, one_us: float, two_us: float) -> Case:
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
            "load_average": [round(x, 2) for x in os.getloadavg()],
        },
    )


def _local(jobs: int, minutes: float) -> Case:
    timings = []
    for slots in (1, 2):
        pool = LocalPool(slots, _no_loss)
        try:
            timings.append(_per_minute_us(pool, jobs, minutes))
        finally:
            pool.close()
    return _scaling_case("local pool", *timings)


def _ray_cases(jobs: int, minutes: float, trips: int) -> list[Case]:
    try:
        import ray  # noqa: PLC0415 (an optional extra)
    except ImportError:
        return []
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ray.init(
        num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING
    )
    try:
        timings = [
            _per_minute_us(RayPool("local", slots, _no_loss), jobs, minutes) for slots in (1, 2)
        ]
        pool = RayPool("local", 1, _no_loss)
        _drain(pool, [_job("warm", 0.05)])
        round_trips = [_drain(pool, [_job(f"empty-{i}", minutes, ())]) for i in range(trips)]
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
    jobs, minutes, trips = (4, 0.25, 5) if quick else (8, 1.0, 20)
    return [_local(jobs, minutes), *_ray_cases(jobs, minutes, trips)]

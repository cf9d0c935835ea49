"""What a worker runs: one job, a parameter set played over fixed seeds against each opposition.

A job is a plain picklable value and ``run_job`` a module-level function, so the local pool and
Ray run the very same code; a job's sessions depend only on the job (seeded sessions), so a
trial repeats exactly wherever it runs.
"""

from __future__ import annotations

import os
import time
import traceback
from dataclasses import dataclass
from typing import Any

from server.maps.params import DEFAULT_PARAMS
from server.sim.profile import PROFILES
from server.sim.session import SessionConfig, run_session


@dataclass(frozen=True, slots=True)
class Job:
    key: str
    """``trial-N``, ``defaults``, ``holdout-N@SEED`` or ``holdout-defaults@SEED``: unique in a
    run."""
    params: dict[str, float]
    """Overrides on the planner's defaults."""
    opponents: tuple[str, ...]
    seeds: tuple[int, ...]
    minutes: float
    profile: str = "modern"
    """The simulator's robot profile (``server.sim.profile.PROFILES``), by name so a job stays a
    plain value."""

    @property
    def sessions(self) -> int:
        return len(self.opponents) * len(self.seeds)

    @property
    def simulated_minutes(self) -> float:
        return self.sessions * self.minutes


def warm_up() -> None:
    """Play a session of a few simulated seconds: every compiled kernel a job needs is loaded."""
    run_job(Job("warm-up", {}, ("chaser",), (0,), 0.05))


def run_job(job: Job) -> dict[str, Any]:
    """Play every session of ``job``; ``{"sessions": [...]}`` or, if it raised, ``{"error"}``.

    The job's own exceptions come back as a value, so a bad parameter set fails its trial and
    nothing else; only a dead worker is left for the backend to see.
    """
    start, cpu_start = time.perf_counter(), time.process_time()
    try:
        params = DEFAULT_PARAMS.updated(job.params)
        profile = PROFILES[job.profile]
        sessions = []
        for opponents in job.opponents:
            for seed in job.seeds:
                config = SessionConfig(
                    opponents=opponents,
                    minutes=job.minutes,
                    seed=seed,
                    params=params,
                    profile=profile,
                )
                sessions.append({"opponents": opponents, **run_session(config)})
    except Exception as error:
        last = traceback.extract_tb(error.__traceback__)[-1]
        where = f"{os.path.basename(last.filename)}:{last.lineno}"
        return {"error": f"{type(error).__name__}: {error} ({where})", "pid": os.getpid()}
    return {
        "sessions": sessions,
        "elapsed_s": round(time.perf_counter() - start, 3),
        "cpu_s": round(time.process_time() - cpu_start, 3),
        "pid": os.getpid(),
    }

"""One tune from start to preset, shared by the command line and the console: start the backend,
open the journal, search, save the best weights as a preset and plot the search."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from server.console.presets import PresetStore
from server.maps.params import DEFAULT_PARAMS
from server.tune.backends import Backend, OnLost
from server.tune.jobs import Job
from server.tune.journal import Journal
from server.tune.report import plot
from server.tune.search import OnResult, TuneConfig, Tuner

MakeBackend = Callable[[OnLost], Backend]
OnStart = Callable[[Tuner], None]


def execute(
    config: TuneConfig,
    make_backend: MakeBackend,
    out: Path,
    presets: PresetStore,
    preset: str,
    *,
    on_start: OnStart | None = None,
    on_result: OnResult | None = None,
) -> dict[str, Any]:
    """The summary of a finished tune (``preset`` and ``plot`` are the files written).

    Raises BackendError or JournalError before any trial runs, PresetError at the end; an
    exception from ``on_result`` (an interrupt, a stop) ends the workers and propagates.
    """
    journals: list[Journal] = []

    def on_lost(job: Job, attempt: int, why: str) -> None:
        event = {"event": "worker_lost", "key": job.key, "attempt": attempt, "why": why}
        for journal in journals:
            journal.add_event(event)

    start = time.perf_counter()
    # The backend first: an unreachable cluster leaves no journal behind.
    backend = make_backend(on_lost)
    finished = False
    try:
        journals.append(Journal(out, config.describe()))
        tuner = Tuner(config, backend, journals[0])
        if on_start is not None:
            on_start(tuner)
        summary = tuner.run(on_result)
        finished = True
    finally:
        try:
            backend.close(kill=not finished)
        finally:
            for journal in journals:
                journal.close()
    summary["wall_s"] = round(time.perf_counter() - start, 2)
    summary["preset"] = None
    best = summary["best"]
    if best is not None:
        saved = presets.save(
            preset, DEFAULT_PARAMS.updated(best["params"]), tuned=provenance(config, summary)
        )
        summary["preset"] = str(saved.resolve())
    summary["plot"] = str(plot(summary, config.dims, out.with_suffix(".png")).resolve())
    summary["out"] = str(out.resolve())
    summary["config"] = config.describe()
    return contract_order(summary)


def provenance(config: TuneConfig, summary: dict[str, Any]) -> dict[str, Any]:
    """What the preset file records of its tune: the simulator profile and sessions it was
    tuned on, and the held-out verdict against the defaults."""
    best = summary["best"]
    return {
        "profile": config.profile,
        "objective": config.objective,
        "opponents": list(config.opponents),
        "minutes": config.minutes,
        "seed": config.seed,
        "trial": best["trial"],
        "holdout_seeds": summary["holdout_seeds"],
        "holdout_objective": best["objective"],
        "defaults_holdout_objective": summary["defaults"]["holdout_objective"],
        "vs_defaults": best["vs_defaults"],
    }


def contract_order(summary: dict[str, Any]) -> dict[str, Any]:
    """DESIGN.md §3's keys first: trials, best, preset."""
    head = {key: summary[key] for key in ("trials", "best", "preset")}
    return {**head, **{k: v for k, v in summary.items() if k not in head}}

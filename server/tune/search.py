"""The driver of a tune: Optuna's sampler asks, the backend plays, the journal remembers.

Determinism: trial k is asked right after trial k - window is told, and results are told in
trial order, so the sampler sees the same history at every ask whatever the timing, the
backend or the number of processes; the search's path depends only on the configuration
(seed and window included). A resumed run asks the same trials again and reads the finished
ones from the journal instead of playing them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from decimal import Decimal
from typing import Any

import optuna

from server.tune import objective as obj
from server.tune.backends import Backend, Outcome
from server.tune.jobs import Job
from server.tune.journal import Journal, JournalError
from server.tune.space import Dimension

SAMPLERS = ("tpe", "random")
HOLDOUT_OFFSET = 500
"""Held-out seeds start this far above the training seeds of the same ``--seed``."""


@dataclass(frozen=True, slots=True)
class TuneConfig:
    dims: tuple[Dimension, ...]
    budget: int = 20
    sessions_per_trial: int = 2
    """Seeds per trial; each is played against every opposition."""
    minutes: float = 1.0
    opponents: tuple[str, ...] = ("stationary", "chaser")
    objective: str = "goal-diff"
    sampler: str = "tpe"
    seed: int = 0
    holdout: int = 4
    """Held-out seeds, each against every opposition, for the best trials and the defaults."""
    top: int = 3
    """How many of the best trials the held-out seeds re-score."""
    window: int = 4
    """Trials in flight at once (and so asked before the latest results are known)."""
    profile: str = "modern"
    """The simulator's robot profile every session plays in (``server.sim.profile``)."""

    @property
    def train_seeds(self) -> tuple[int, ...]:
        return tuple(self.seed * 1000 + i for i in range(self.sessions_per_trial))

    @property
    def holdout_seeds(self) -> tuple[int, ...]:
        return tuple(self.seed * 1000 + HOLDOUT_OFFSET + i for i in range(self.holdout))

    def describe(self) -> dict[str, Any]:
        """Everything that decides the results (the journal's header)."""
        return {
            "space": [dim.as_dict() for dim in self.dims],
            "budget": self.budget,
            "sessions_per_trial": self.sessions_per_trial,
            "minutes": self.minutes,
            "opponents": list(self.opponents),
            "objective": self.objective,
            "sampler": self.sampler,
            "seed": self.seed,
            "holdout": self.holdout,
            "top": self.top,
            "window": self.window,
            "profile": self.profile,
        }

    def job(self, key: str, params: dict[str, float], seeds: tuple[int, ...]) -> Job:
        return Job(key, params, self.opponents, seeds, self.minutes, self.profile)


def _sampler(config: TuneConfig) -> optuna.samplers.BaseSampler:
    if config.sampler == "random":
        return optuna.samplers.RandomSampler(seed=config.seed)
    startup = min(10, max(4, config.budget // 4))
    return optuna.samplers.TPESampler(seed=config.seed, n_startup_trials=startup)


def _decimals(step: float) -> int:
    return max(0, -int(Decimal(str(step)).as_tuple().exponent))


OnResult = Callable[[dict[str, Any]], None]


class Tuner:
    """One tune: ``run`` plays it to the end (or resumes it) and returns the summary."""

    def __init__(self, config: TuneConfig, backend: Backend, journal: Journal) -> None:
        self.config = config
        self.backend = backend
        self.journal = journal
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        self.study = optuna.create_study(direction="maximize", sampler=_sampler(config))
        self._dists: dict[str, optuna.distributions.BaseDistribution] = {
            d.name: optuna.distributions.FloatDistribution(d.low, d.high, step=d.step)
            for d in config.dims
        }
        self._asked: dict[int, optuna.Trial] = {}
        self._finished: dict[str, dict[str, Any]] = {}
        self.resumed = sum(key.startswith("trial-") for key in journal.results)

    # -- jobs -------------------------------------------------------------------------------

    def _start(self, job: Job) -> None:
        if job.key in self.journal.results:
            self._finished[job.key] = self.journal.results[job.key]
        else:
            self.backend.submit(job)

    def _record(self, job: Job, outcome: Outcome) -> dict[str, Any]:
        record: dict[str, Any] = {"key": job.key, "params": job.params}
        if "error" in outcome:
            record.update(state="failed", objective=None, error=outcome["error"])
        else:
            sessions = outcome["sessions"]
            record.update(
                state="complete",
                objective=obj.score(self.config.objective, sessions, job.minutes),
                per_opponent=obj.per_opponent(sessions, job.minutes),
                sessions=sessions,
                elapsed_s=outcome.get("elapsed_s"),
            )
        record.update(attempts=outcome.get("attempts", 1), pid=outcome.get("pid"))
        return record

    def _wait_for(self, key: str, on_result: OnResult | None) -> dict[str, Any]:
        while key not in self._finished:
            job, outcome = self.backend.next_done()
            record = self._record(job, outcome)
            self.journal.add_result(record)
            self._finished[job.key] = record
            if on_result is not None and job.key.startswith("trial-"):
                on_result(record)
        return self._finished[key]

    # -- the search -------------------------------------------------------------------------

    def _ask(self, number: int) -> None:
        trial = self.study.ask(self._dists)
        assert trial.number == number
        params = {
            d.name: round(float(trial.params[d.name]), _decimals(d.step)) for d in self.config.dims
        }
        key = f"trial-{number}"
        stored = self.journal.results.get(key)
        if stored is not None and stored["params"] != params:
            raise JournalError(
                f"{self.journal.path}: trial {number} asks {params}, the journal has "
                f"{stored['params']}; it was written by another version of the search"
            )
        self._asked[number] = trial
        self._start(self.config.job(key, params, self.config.train_seeds))

    def _tell(self, number: int, record: dict[str, Any]) -> None:
        trial = self._asked.pop(number)
        if record["state"] == "complete":
            self.study.tell(trial, record["objective"])
        else:
            self.study.tell(trial, state=optuna.trial.TrialState.FAIL)

    def run(self, on_result: OnResult | None = None) -> dict[str, Any]:
        config = self.config
        self._start(config.job("defaults", {}, config.train_seeds))
        for number in range(min(config.window, config.budget)):
            self._ask(number)
        trials = []
        for number in range(config.budget):
            record = self._wait_for(f"trial-{number}", on_result)
            self._tell(number, record)
            trials.append(record)
            if number + config.window < config.budget:
                self._ask(number + config.window)
        defaults = self._wait_for("defaults", on_result)
        return self._holdout(trials, defaults)

    def _holdout(self, trials: list[dict[str, Any]], defaults: dict[str, Any]) -> dict[str, Any]:
        config = self.config
        complete = [t for t in trials if t["state"] == "complete"]
        ranked = sorted(complete, key=lambda t: (-t["objective"], _number(t)))[: config.top]
        seeds = config.holdout_seeds
        self._start_held("defaults", {})
        for trial in ranked:
            self._start_held(str(_number(trial)), trial["params"])
        base = self._wait_held("defaults")
        z = obj.margin(len(ranked))
        rescored = []
        for trial in ranked:
            held = self._wait_held(str(_number(trial)))
            entry: dict[str, Any] = {"trial": _number(trial), "train_objective": trial["objective"]}
            if held["state"] == "complete" and base["state"] == "complete":
                entry["objective"] = held["objective"]
                entry["per_opponent"] = held["per_opponent"]
                entry["holdout_ci"] = obj.mean_ci(
                    config.objective, held["sessions"], config.minutes
                )
                entry["vs_defaults"] = obj.paired(
                    config.objective, held["sessions"], base["sessions"], config.minutes, z
                )
            else:
                entry["objective"] = None
                entry["error"] = held.get("error") or base.get("error")
            rescored.append(entry)
        scored = [e for e in rescored if e["objective"] is not None]
        best_entry = max(scored, key=lambda e: e["objective"], default=None)
        best = None
        if best_entry is not None:
            trial = next(t for t in ranked if _number(t) == best_entry["trial"])
            best = {**best_entry, "params": trial["params"]}
        return {
            "trials": [compact(t) for t in trials],
            "defaults": {
                "objective": defaults.get("objective"),
                "holdout_objective": base.get("objective"),
                "holdout_ci": obj.mean_ci(config.objective, base["sessions"], config.minutes)
                if base["state"] == "complete"
                else None,
                "per_opponent": base.get("per_opponent"),
            },
            "holdout_seeds": list(seeds),
            "holdout": rescored,
            "best": best,
            "events": self.journal.events,
            "resumed_trials": self.resumed,
            "simulated_minutes": self._simulated_minutes(),
        }

    # A held-out re-score is one job per held-out seed (each against every opposition), not one
    # job of all of them: the defaults and the top trials' re-scores then share out evenly over
    # the workers instead of leaving all but one idle while the last big job runs.

    def _start_held(self, name: str, params: dict[str, float]) -> None:
        for seed in self.config.holdout_seeds:
            self._start(self.config.job(f"holdout-{name}@{seed}", params, (seed,)))

    def _wait_held(self, name: str) -> dict[str, Any]:
        """The re-score of ``name`` over every held-out seed, as one record."""
        parts = [self._wait_for(f"holdout-{name}@{s}", None) for s in self.config.holdout_seeds]
        failed = next((p for p in parts if p["state"] != "complete"), None)
        if failed is not None:
            return {"state": "failed", "objective": None, "error": failed.get("error")}
        sessions = [session for part in parts for session in part["sessions"]]
        minutes = self.config.minutes
        return {
            "state": "complete",
            "objective": obj.score(self.config.objective, sessions, minutes),
            "per_opponent": obj.per_opponent(sessions, minutes),
            "sessions": sessions,
        }

    def _simulated_minutes(self) -> float:
        """Match-minutes behind this summary (played now or read back from the journal)."""
        sessions = sum(len(r.get("sessions", ())) for r in self._finished.values())
        return round(sessions * self.config.minutes, 3)


def _number(record: dict[str, Any]) -> int:
    return int(str(record["key"]).rpartition("-")[2])


def compact(record: dict[str, Any]) -> dict[str, Any]:
    """A trial for the summary: its number and scores, without every session's metrics."""
    out = {"trial": _number(record)}
    out.update((k, v) for k, v in record.items() if k not in {"kind", "key", "sessions"})
    return out


def best_so_far(trials: list[dict[str, Any]]) -> float:
    values = [t["objective"] for t in trials if t.get("objective") is not None]
    return max(values, default=-math.inf)

"""Headless sessions (paper §4.2): one seeded, timed match per session, in parallel processes.

A session's numbers depend only on its configuration and seed (start jitter and vision noise
come from ``np.random.default_rng(seed)``), so a pool of any size gives the same results.
"""

from __future__ import annotations

import math
import multiprocessing
import statistics
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from server.maps.control_arm import control_arm_plan
from server.maps.params import DEFAULT_PARAMS, Params
from server.maps.planner import Planner
from server.sim.engine import Match, MatchConfig, VisionConfig
from server.sim.failures import Failure, run_with_failures
from server.sim.opponents import LAYOUTS
from server.sim.profile import MODERN, RobotProfile

METRICS: tuple[str, ...] = (
    "goals_for",
    "goals_against",
    "locked_robots",
    "free_balls",
    "possession_pct",
    "collisions",
    "collisions_opponent",
    "locked_time_s",
    "ball_out",
    "kicks",
    "kicks_on_goal",
)


@dataclass(frozen=True, slots=True)
class SessionConfig:
    coordination: bool = True
    opponents: str = "stationary"
    minutes: float = 5.0
    seed: int = 0
    profile: RobotProfile = MODERN
    """The robots, their vision and radio (``server.sim.profile``)."""
    vision: VisionConfig | None = None
    """Vision overriding the profile's (None: the profile's)."""
    params: Params = DEFAULT_PARAMS
    """The planner's parameters (coordination on only)."""
    failures: tuple[Failure, ...] = ()
    """Robots that fail during the session (``server.sim.failures``)."""
    reallocation: bool | None = None
    """Reallocation on or off (None: as ``params`` has it)."""

    def __post_init__(self) -> None:
        if self.opponents not in LAYOUTS:
            raise ValueError(f"unknown opponents {self.opponents!r}; choose from {list(LAYOUTS)}")
        if not (isinstance(self.minutes, int | float) and math.isfinite(self.minutes)):
            raise ValueError(f"minutes must be a number, got {self.minutes!r}")
        if not 0 < self.minutes <= 120:
            raise ValueError(f"minutes must be in (0, 120], got {self.minutes}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {self.seed!r}")

    def match_config(self) -> MatchConfig:
        """The profile's match against these opponents, with the vision override if any."""
        config = self.profile.match_config(self.opponents)
        return config if self.vision is None else replace(config, vision=self.vision)

    def describe(self) -> dict[str, Any]:
        match = self.match_config()
        return {
            "coordination": "on" if self.coordination else "off",
            "opponents": self.opponents,
            "minutes": self.minutes,
            "profile": self.profile.name,
            "vision": {"source": "truth", **asdict(match.vision)},
            "radio": asdict(match.radio),
            "params_changed": self.planner_params().changed(),
            "failures": [f"{f.role}@{f.at_s:g}" for f in self.failures],
        }

    def planner_params(self) -> Params:
        if self.reallocation is None:
            return self.params
        return self.params.updated({"reallocation": 1.0 if self.reallocation else 0.0})


def build_match(config: SessionConfig) -> Match:
    """The match a session plays, with the planner (coordination on) or the control arm."""
    rng = np.random.default_rng(config.seed)
    match_config = config.match_config()
    if not config.coordination:
        return Match(match_config, control_arm_plan, rng)
    planner = Planner(config.planner_params())
    match = Match(match_config, planner.step, rng)
    match.on_restart = planner.reset
    return match


def run_session(config: SessionConfig) -> dict[str, Any]:
    """Play one session to its running-clock length; its metrics as a JSON-ready dict."""
    match = build_match(config)
    cover_s = run_with_failures(match, config.failures, config.minutes * 60.0)
    metrics, contacts = match.metrics, match.physics.contacts
    out: dict[str, Any] = {
        "seed": config.seed,
        "goals_for": metrics.goals_for,
        "goals_against": metrics.goals_against,
        "locked_robots": metrics.locked_robots,
        "free_balls": metrics.free_balls,
        "possession_pct": round(metrics.possession_pct, 2),
        "collisions": contacts.collisions_home,
        "collisions_opponent": contacts.collisions_opponent,
        "locked_time_s": round(metrics.locked_time_s, 2),
        "ball_out": match.ball_out,
        "kicks": match.kicks,
        "kicks_on_goal": match.kicks_on_goal,
    }
    if config.failures:
        out["failures"] = len(cover_s)
        out["cover_s"] = [round(seconds, 2) for seconds, _ in cover_s]
        out["covered"] = [covered for _, covered in cover_s]
    return out


def summarise(sessions: Sequence[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Mean and sample standard deviation of every metric over sessions."""
    out: dict[str, dict[str, float]] = {}
    for name in METRICS:
        values = [float(s[name]) for s in sessions]
        out[name] = {
            "mean": round(statistics.fmean(values), 4) if values else 0.0,
            "sd": round(statistics.stdev(values), 4) if len(values) > 1 else 0.0,
        }
    return out


def session_configs(base: SessionConfig, sessions: int) -> list[SessionConfig]:
    """``sessions`` configurations with consecutive seeds from ``base.seed``."""
    return [replace(base, seed=base.seed + i) for i in range(sessions)]


def run_sessions(
    configs: Sequence[SessionConfig],
    *,
    workers: int = 1,
    on_done: Callable[[], None] | None = None,
) -> list[dict[str, Any]]:
    """Every session's result, in the order given; ``workers`` > 1 runs a process pool."""
    if workers <= 1 or len(configs) <= 1:
        results = []
        for config in configs:
            results.append(run_session(config))
            if on_done is not None:
                on_done()
        return results
    # "spawn": a forked child of a process with threads (numba, tqdm) can deadlock.
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = {pool.submit(run_session, config): i for i, config in enumerate(configs)}
        slots: list[dict[str, Any] | None] = [None] * len(configs)
        for future in as_completed(futures):
            slots[futures[future]] = future.result()
            if on_done is not None:
                on_done()
    return [result for result in slots if result is not None]

"""Tiny tunes for the tests: a few trials of sessions a few simulated seconds long."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from server.tune.search import TuneConfig
from server.tune.space import parse_space

SPACE = "kick_opponent_height,clear_path_height"
MINUTES = 10 / 60  # ten simulated seconds per session
TINY = TuneConfig(
    dims=parse_space(SPACE),
    budget=4,
    sessions_per_trial=1,
    minutes=MINUTES,
    holdout=2,
    top=2,
    window=4,
)


def tinier(**changes: Any) -> TuneConfig:
    """Three trials of five-second sessions against the chaser alone."""
    base: dict[str, Any] = {"budget": 3, "minutes": 5 / 60, "opponents": ("chaser",), "top": 1}
    return replace(TINY, **{**base, **changes})

"""Objectives from the match metrics, and the paired comparison that tells a win from noise.

Every objective is a mean of per-session scores, so two parameter sets played on the same seeds
can be compared session by session (a paired difference, whose spread is the noise).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Sequence
from typing import Any

# Locks and free balls per 5 minutes cost a hundredth of a goal each: they only decide between
# trials whose goal difference ties, which with whole goals over a few sessions is common.
TIE_BREAK = 0.01

Session = dict[str, Any]


def _per_5min(count: float, minutes: float) -> float:
    return count * 5.0 / minutes


def _tie_break(session: Session, minutes: float) -> float:
    return TIE_BREAK * _per_5min(session["locked_robots"] + session["free_balls"], minutes)


def goal_diff(session: Session, minutes: float) -> float:
    goals = session["goals_for"] - session["goals_against"]
    return _per_5min(goals, minutes) - _tie_break(session, minutes)


def goals_for(session: Session, minutes: float) -> float:
    return _per_5min(session["goals_for"], minutes) - _tie_break(session, minutes)


def goals_against(session: Session, minutes: float) -> float:
    return -_per_5min(session["goals_against"], minutes) - _tie_break(session, minutes)


OBJECTIVES: dict[str, Callable[[Session, float], float]] = {
    "goal-diff": goal_diff,
    "goals-for": goals_for,
    "goals-against": goals_against,
}
"""Higher is better for each; ``goals-against`` is the goals conceded, negated."""


def session_scores(objective: str, sessions: Sequence[Session], minutes: float) -> list[float]:
    score = OBJECTIVES[objective]
    return [score(session, minutes) for session in sessions]


def score(objective: str, sessions: Sequence[Session], minutes: float) -> float:
    """The objective of one job: the mean per-session score (opponents weigh alike)."""
    return round(statistics.fmean(session_scores(objective, sessions, minutes)), 6)


def per_opponent(sessions: Sequence[Session], minutes: float) -> dict[str, float]:
    """Goal difference per 5 minutes against each opposition, for the table."""
    out: dict[str, list[float]] = {}
    for session in sessions:
        goals = session["goals_for"] - session["goals_against"]
        out.setdefault(session["opponents"], []).append(_per_5min(goals, minutes))
    return {name: round(statistics.fmean(values), 3) for name, values in out.items()}


def paired(
    objective: str, candidate: Sequence[Session], baseline: Sequence[Session], minutes: float
) -> dict[str, float | bool]:
    """Candidate minus baseline on the same sessions: the mean, its standard error, and whether
    the mean is more than two standard errors above zero (beyond the noise)."""
    keys = [(s["opponents"], s["seed"]) for s in candidate]
    if keys != [(s["opponents"], s["seed"]) for s in baseline]:
        raise ValueError("paired scores need the same sessions in the same order")
    diffs = [
        a - b
        for a, b in zip(
            session_scores(objective, candidate, minutes),
            session_scores(objective, baseline, minutes),
            strict=True,
        )
    ]
    mean = statistics.fmean(diffs)
    se = statistics.stdev(diffs) / math.sqrt(len(diffs)) if len(diffs) > 1 else math.inf
    return {
        "diff": round(mean, 4),
        "se": round(se, 4) if math.isfinite(se) else -1.0,
        "beats": bool(math.isfinite(se) and mean - 2.0 * se > 0.0),
    }

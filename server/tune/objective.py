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


def result(session: Session, minutes: float) -> float:
    """Won, drawn or lost (1, 0, -1) per session, whatever the margin.

    In the simulator a goal restarts with a kick-off from the centre spot, and a kick-off often
    scores straight away, so one goal tends to bring a run of them: a session's goal count is
    heavy-tailed (0 in one seed, 20 in the next), and the goal difference's noise is mostly
    those runs. The result counts each session once, so a run cannot outweigh the rest.
    """
    goals = session["goals_for"] - session["goals_against"]
    return float((goals > 0) - (goals < 0)) - _tie_break(session, minutes)


OBJECTIVES: dict[str, Callable[[Session, float], float]] = {
    "goal-diff": goal_diff,
    "goals-for": goals_for,
    "goals-against": goals_against,
    "result": result,
}
"""Higher is better for each; ``goals-against`` is the goals conceded, negated; ``result`` is
won 1, drawn 0, lost -1 per session (not per 5 minutes)."""


def session_scores(objective: str, sessions: Sequence[Session], minutes: float) -> list[float]:
    score = OBJECTIVES[objective]
    return [score(session, minutes) for session in sessions]


def score(objective: str, sessions: Sequence[Session], minutes: float) -> float:
    """The objective of one job: the mean per-session score (opponents weigh alike)."""
    return round(statistics.fmean(session_scores(objective, sessions, minutes)), 6)


def mean_ci(objective: str, sessions: Sequence[Session], minutes: float) -> dict[str, Any]:
    """One weight set's held-out score: the mean per-session score and its 95 % interval
    (mean ± 1.96 standard errors; None with a single session)."""
    scores = session_scores(objective, sessions, minutes)
    mean = statistics.fmean(scores)
    half = 1.96 * statistics.stdev(scores) / math.sqrt(len(scores)) if len(scores) > 1 else None
    return {
        "mean": round(mean, 4),
        "ci_low": None if half is None else round(mean - half, 4),
        "ci_high": None if half is None else round(mean + half, 4),
        "sessions": len(scores),
    }


def per_opponent(sessions: Sequence[Session], minutes: float) -> dict[str, float]:
    """Goal difference per 5 minutes against each opposition, for the table."""
    out: dict[str, list[float]] = {}
    for session in sessions:
        goals = session["goals_for"] - session["goals_against"]
        out.setdefault(session["opponents"], []).append(_per_5min(goals, minutes))
    return {name: round(statistics.fmean(values), 3) for name, values in out.items()}


def margin(compared: int) -> float:
    """Standard errors a difference must clear to be beyond the noise: a two-sided 95 % test
    (1.96), Bonferroni-corrected when the winner is the best of ``compared`` re-scored trials
    (picking the best of three on the held-out seeds would otherwise flatter it)."""
    return statistics.NormalDist().inv_cdf(1.0 - 0.025 / max(1, compared))


def paired(
    objective: str,
    candidate: Sequence[Session],
    baseline: Sequence[Session],
    minutes: float,
    z: float = 2.0,
) -> dict[str, Any]:
    """Candidate minus baseline on the same sessions: the mean, its standard error, the interval
    mean ± z se, and whether all of it is above zero (beyond the noise)."""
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
    finite = math.isfinite(se)
    return {
        "diff": round(mean, 4),
        "se": round(se, 4) if finite else -1.0,
        "z": round(z, 3),
        "ci_low": round(mean - z * se, 4) if finite else None,
        "ci_high": round(mean + z * se, 4) if finite else None,
        "sessions": len(diffs),
        "beats": bool(finite and mean - z * se > 0.0),
    }

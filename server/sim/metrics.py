"""The experiment's metrics (paper §4.2, Tables 1 and 2), defined precisely in docs/simulator.md.

Locked robots are events, one per deadlock as an observer at the side of the field would count
it: a robot with motion intent, touching another robot or a block, that stays within 3 cm of
one point for 2 s of running clock; the event ends once it has moved 5 cm from where the lock
began. A robot that locks again where it was locked (within 0.15 m) within 5 s of getting free
is still in the same deadlock: its stall backoff and retry, not a new lock. A restart does not
end a lock by itself: only the robots it moves are freed (by moving). Possession and
robot-robot collisions are reported beside them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True, slots=True)
class LockRule:
    window_s: float = 2.0
    still_radius_m: float = 0.03
    release_m: float = 0.05
    same_lock_s: float = 5.0
    """A lock whose 2 s window began within this long after the robot's last release ..."""
    same_lock_m: float = 0.15
    """... and within this distance of where that lock began is the same deadlock."""


@dataclass(slots=True)
class _LockState:
    anchor: tuple[float, float] | None = None
    since_s: float = 0.0
    locked_at: tuple[float, float] | None = None
    last_lock: tuple[float, float] | None = None
    """Where the robot's last lock began, and (``released_s``) when it got free of it."""
    released_s: float = -math.inf


@dataclass(slots=True)
class Metrics:
    """Accumulates one session's metrics from samples taken while the clock runs."""

    n_robots: int
    rule: LockRule = field(default_factory=LockRule)
    control_radius_m: float = 0.12
    goals_for: int = 0
    goals_against: int = 0
    free_balls: int = 0
    locked_robots: int = 0
    locked_time_s: float = 0.0
    possession_s: float = 0.0
    sampled_s: float = 0.0
    _locks: list[_LockState] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._locks = [_LockState() for _ in range(self.n_robots)]

    def sample(
        self,
        clock_s: float,
        dt_s: float,
        home_xy: list[tuple[float, float]],
        intent: list[bool],
        touching: list[bool],
        ball_xy: tuple[float, float],
        opponents_xy: list[tuple[float, float]],
    ) -> None:
        """One sample at running time ``clock_s``, standing for the last ``dt_s`` of play."""
        self.sampled_s += dt_s
        rule = self.rule
        for state, (x, y), wants, touches in zip(
            self._locks, home_xy, intent, touching, strict=True
        ):
            if state.locked_at is not None:
                self.locked_time_s += dt_s
                if math.hypot(x - state.locked_at[0], y - state.locked_at[1]) >= rule.release_m:
                    state.last_lock, state.released_s = state.locked_at, clock_s
                    state.locked_at = None
                    state.anchor = None
                continue
            if not (wants and touches):
                state.anchor = None
                continue
            anchor = state.anchor
            if anchor is None or math.hypot(x - anchor[0], y - anchor[1]) > rule.still_radius_m:
                state.anchor = (x, y)
                state.since_s = clock_s
            elif clock_s - state.since_s >= rule.window_s - 1e-9:
                last = state.last_lock
                same = (
                    last is not None
                    and state.since_s - state.released_s <= rule.same_lock_s
                    and math.hypot(x - last[0], y - last[1]) <= rule.same_lock_m
                )
                self.locked_robots += 0 if same else 1
                state.locked_at = (x, y)
        # Possession: the robot nearest the ball is ours and has it within control range.
        bx, by = ball_xy
        ours = min((math.hypot(x - bx, y - by) for x, y in home_xy), default=math.inf)
        theirs = min((math.hypot(x - bx, y - by) for x, y in opponents_xy), default=math.inf)
        if ours <= self.control_radius_m and ours < theirs:
            self.possession_s += dt_s

    @property
    def possession_pct(self) -> float:
        return 100.0 * self.possession_s / self.sampled_s if self.sampled_s > 0 else 0.0

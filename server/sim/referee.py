"""The referee and the match clock: goals, kick-offs and free balls (docs/simulator.md, "Rules").

Pure: it is told the ball's position and how much running time passed, and answers with the
event, if any. The session stops the clock while it carries out the restart the event calls for.
Free balls follow the paper's §4.2 ("the ball being stationary for around ten seconds").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

from server.field import DEFAULT_FIELD, FieldSpec


class Event(StrEnum):
    GOAL_FOR = "goal_for"
    GOAL_AGAINST = "goal_against"
    FREE_BALL = "free_ball"
    BALL_OUT = "ball_out"
    """The ball got outside the walls without entering a goal (should never happen)."""


@dataclass(frozen=True, slots=True)
class RefereeConfig:
    field: FieldSpec = DEFAULT_FIELD
    ball_radius_m: float = 0.02135
    free_ball_radius_m: float = 0.05
    free_ball_time_s: float = 10.0
    restart_hold_s: float = 0.5
    """Stopped clock after each restart while the robots halt and vision catches up."""

    def __post_init__(self) -> None:
        for name in ("ball_radius_m", "free_ball_radius_m", "free_ball_time_s"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"referee.{name} must be a positive finite number, got {value!r}")
        if self.restart_hold_s < 0:
            raise ValueError(f"referee.restart_hold_s must be >= 0, got {self.restart_hold_s}")

    def free_ball_spots(self) -> tuple[tuple[float, float], ...]:
        """Where a free ball is put back: the four quarter points of the field."""
        qx, qy = self.field.length_m / 4.0, self.field.width_m / 4.0
        return ((-qx, -qy), (-qx, qy), (qx, -qy), (qx, qy))


class Referee:
    """Watches the ball over running time. Call ``restarted`` after carrying out a restart."""

    def __init__(self, config: RefereeConfig = RefereeConfig()) -> None:
        self.config = config
        self.clock_s = 0.0
        """Running (match) clock; it does not advance while stopped for restarts."""
        self._anchor: tuple[float, float] | None = None
        self._still_s = 0.0

    def observe(self, ball_x_m: float, ball_y_m: float, dt_s: float) -> Event | None:
        """Advance the running clock by dt_s with the ball at (x, y); return a decision if any."""
        cfg, fld = self.config, self.config.field
        self.clock_s += dt_s
        # A goal: the ball wholly over the goal line, inside the goal box.
        over_line_m = abs(ball_x_m) - fld.half_length_m
        if over_line_m >= cfg.ball_radius_m and abs(ball_y_m) <= fld.goal_width_m / 2.0:
            return Event.GOAL_FOR if ball_x_m > 0 else Event.GOAL_AGAINST
        if over_line_m > cfg.ball_radius_m or abs(ball_y_m) > fld.half_width_m + cfg.ball_radius_m:
            return Event.BALL_OUT
        anchor = self._anchor
        if (
            anchor is None
            or math.hypot(ball_x_m - anchor[0], ball_y_m - anchor[1]) > cfg.free_ball_radius_m
        ):
            self._anchor = (ball_x_m, ball_y_m)
            self._still_s = 0.0
            return None
        self._still_s += dt_s
        # A small epsilon: 10 s of fixed steps sums to 9.999999... in floating point.
        if self._still_s >= cfg.free_ball_time_s - 1e-9:
            return Event.FREE_BALL
        return None

    def restarted(self) -> None:
        """The restart is done: forget where the ball was resting."""
        self._anchor = None
        self._still_s = 0.0

    def free_ball_spot(self, ball_x_m: float, ball_y_m: float) -> tuple[float, float]:
        spots = self.config.free_ball_spots()
        return min(spots, key=lambda s: math.hypot(s[0] - ball_x_m, s[1] - ball_y_m))

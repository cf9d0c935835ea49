"""The league's vision frame seen from one team: which colour is home, which goal is ours.

League vision uses millimetres, origin at the field centre, +x along the field, +y to the left of
+x, but its +x points to whichever goal the referee says: the referee's
``blue_team_on_positive_half`` tells which team defends the goal at +x. Our frame
(docs/conventions.md) always has the home goal at -x, so when our goal is at league +x the frame
is turned half a turn (x, y, theta to -x, -y, theta + pi), which keeps +y to the left of +x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

MM_PER_M = 1000.0


class TeamColour(StrEnum):
    YELLOW = "yellow"
    BLUE = "blue"

    @property
    def other(self) -> TeamColour:
        return TeamColour.BLUE if self is TeamColour.YELLOW else TeamColour.YELLOW


def wrap_rad(theta_rad: float) -> float:
    """An angle wrapped to [-pi, pi)."""
    return (theta_rad + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True, slots=True)
class LeagueView:
    """Our colour and whether our goal is at league +x (``flip``)."""

    colour: TeamColour = TeamColour.YELLOW
    flip: bool = False

    @classmethod
    def for_side(cls, colour: TeamColour, blue_on_positive_half: bool | None) -> LeagueView:
        """The view for ``colour`` once the referee has told the sides (None: not told, and our
        goal is taken to be at league -x, the frame as it is)."""
        if blue_on_positive_half is None:
            return cls(colour, False)
        ours_on_positive = blue_on_positive_half == (colour is TeamColour.BLUE)
        return cls(colour, ours_on_positive)

    def to_ours(self, x_m: float, y_m: float) -> tuple[float, float]:
        """A point (or a vector) of the league frame, in metres, in our frame."""
        return (-x_m, -y_m) if self.flip else (x_m, y_m)

    def to_league(self, x_m: float, y_m: float) -> tuple[float, float]:
        """A point (or a vector) of our frame in the league frame, still in metres."""
        return (-x_m, -y_m) if self.flip else (x_m, y_m)

    def angle_to_ours(self, theta_rad: float) -> float:
        return wrap_rad(theta_rad + math.pi) if self.flip else wrap_rad(theta_rad)

    def angle_to_league(self, theta_rad: float) -> float:
        return self.angle_to_ours(theta_rad)  # half a turn is its own inverse

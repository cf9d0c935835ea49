"""The marker spec of DESIGN.md §6 (after the paper's two coloured balls on each robot's top)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any


@dataclass(frozen=True, slots=True)
class MarkerSpec:
    """What the robots and the ball look like from above. Colours name classes of the profile;
    home and opponent colours are swappable (a team's colour is the referee's choice)."""

    home_colour: str = "yellow"
    opponent_colour: str = "blue"
    heading_colour: str = "pink"
    ball_colour: str = "orange"
    marker_diameter_m: float = 0.040
    heading_offset_m: float = 0.050
    """Distance from the team marker's centre to the heading marker's, along the heading."""
    robot_radius_m: float = 0.075
    robot_height_m: float = 0.12
    """Height of the markers above the carpet (the robot's top), for the parallax correction."""
    ball_diameter_m: float = 0.0427

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name.endswith("_colour"):
                if not isinstance(value, str) or not value:
                    raise ValueError(f"markers.{f.name} must be a colour name, got {value!r}")
            elif isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"markers.{f.name} must be a number, got {value!r}")
            elif (
                not math.isfinite(value) or value < 0 or (value == 0 and f.name != "robot_height_m")
            ):
                raise ValueError(f"markers.{f.name} must be positive and finite, got {value!r}")
        if self.home_colour == self.opponent_colour:
            raise ValueError("markers: home and opponent colours must differ")

    @property
    def ball_radius_m(self) -> float:
        return self.ball_diameter_m / 2.0

    @property
    def marker_area_m2(self) -> float:
        return math.pi * (self.marker_diameter_m / 2.0) ** 2

    @property
    def ball_area_m2(self) -> float:
        return math.pi * self.ball_radius_m**2

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @staticmethod
    def from_json(data: object) -> MarkerSpec:
        if not isinstance(data, Mapping):
            raise ValueError("markers must be an object")
        known = {f.name for f in fields(MarkerSpec)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"markers: unknown field(s) {unknown}")
        return MarkerSpec(**data)


DEFAULT_MARKERS = MarkerSpec()

"""Getting a still ball moving without a kicker (the RoboRoos '98 robots, paper §2.5 and §3.3).

The line approach (get behind the ball on the line to the target, then drive through it) is
the paper's kick: "once in position, it moves towards the ball displacing it towards the goal
coordinates" (§3.3). It cannot start when the spot behind the ball is a wall, a corner or
inside a team-mate's clearance, and a robot that cannot start it circles the ball until the
referee calls a free ball. The paper leaves the '98 approach to its cited navigation paper,
which we do not have, so these are the fall-backs a '98 team would have written, each named
in docs/simulator.md ("The rr98 ball approach"):

- a ball that has lain still for ``still_ns`` gets the paper's plain kick, "a fast drive
  towards the ball" (§2.5): at it and through it from wherever the robot is (not towards its
  own goal), still navigating round the others (``through_others`` turns that off);
- a ball against a side wall or the far end wall is driven along the wall: the line to the
  target would put the spot behind the ball beyond the wall, so the kick line runs along it,
  offset so the robot's centre keeps its margin from the wall and the ball meets the wall
  side of its front face; the last stretch to the spot is driven straight.

A ball pushed into a corner meets the corner panel the small-size regulations of the time put
there ("to avoid balls getting stuck", 3 cm along each wall; ``PhysicsConfig.corner_panel_m``),
which turns it along the other wall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from server.field import FieldSpec


@dataclass(frozen=True, slots=True)
class DigConfig:
    still_m: float = 0.05
    """The ball counts as still while it stays within this of where it stopped."""
    still_ns: int = 2_000_000_000
    """How long the ball lies still before the kicker drives plainly at it (a free ball is
    called after about 10 s)."""
    reach_m: float = 0.7
    """The plain drive starts only this near the ball (centre to ball centre)."""
    through_others: bool = False
    """True: the plain drive runs straight through team-mates' clearances, as the final charge
    does; False: it keeps to the navigation (a sensitivity row, docs/experiments.md)."""
    wall_m: float = 0.12
    """A ball whose centre is this near a wall is against it: the spot behind it on a line
    along the wall would put the robot's centre (8 cm circle) within 4 cm of the wall."""

    def __post_init__(self) -> None:
        for name in ("still_m", "reach_m", "wall_m"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"dig.{name} must be a positive finite number, got {value!r}")
        if self.still_ns <= 0:
            raise ValueError(f"dig.still_ns must be positive, got {self.still_ns}")


class StillBall:
    """How long vision has shown the ball within ``still_m`` of where it stopped.

    Every robot hears the ball in each broadcast, so a robot the planner hands the kick to
    knows at once that the ball has lain still while others tried (the planner hands the kick
    over every second or two when robots crowd the ball).
    """

    def __init__(self, still_m: float) -> None:
        self._still_m = still_m
        self._ref: tuple[float, float] | None = None
        self._since_ns = 0

    def see(self, bx: float, by: float, now_ns: int) -> None:
        """A frame's ball at (bx, by), heard at ``now_ns``."""
        ref = self._ref
        if ref is None or math.hypot(bx - ref[0], by - ref[1]) > self._still_m:
            self._ref = (bx, by)
            self._since_ns = now_ns

    def lost(self) -> None:
        """A frame without the ball: its still time starts again when it is seen."""
        self._ref = None

    def still_ns(self, now_ns: int) -> int:
        return 0 if self._ref is None else now_ns - self._since_ns


def along_wall(
    bx: float,
    by: float,
    tx: float,
    ty: float,
    field: FieldSpec,
    wall_m: float,
    margin_m: float,
    back_m: float,
    home_goal_sign: float,
) -> tuple[float, float, float, float] | None:
    """The kick line for a ball at (bx, by) against a wall: a point on the line and its unit
    direction, the line ``margin_m`` from the wall, or None. Along the far end wall the line
    runs towards the goal mouth; along a side wall towards the target at (tx, ty), or the
    other way (never towards the home end) when the spot ``back_m`` behind the ball would lie
    beyond the end wall (a ball pushed into a far corner meets the corner panel, which turns
    it along the end wall). None too off the walls and against
    the home end wall, whose way along runs into the robot's own goal area."""
    hl, hw = field.half_length_m, field.half_width_m
    lines: list[tuple[float, float, float, float]] = []
    if hl - abs(bx) < wall_m and abs(by) > 0.5 * field.goal_width_m and bx * home_goal_sign < 0:
        uy = -math.copysign(1.0, by)
        if abs(by - uy * back_m) < hw - margin_m:
            lines.append((math.copysign(hl - margin_m, bx), by, 0.0, uy))
    if hw - abs(by) < wall_m:
        toward = 1.0 if tx >= bx else -1.0
        for ux in (toward, -toward):
            # Never back towards the home end: the corner panel there turns the ball along
            # the home end wall, across the robot's own goal mouth.
            if ux != toward and ux * home_goal_sign > 0:
                break
            if abs(bx - ux * back_m) < hl - margin_m:
                lines.append((bx, math.copysign(hw - margin_m, by), ux, 0.0))
                break
    return lines[0] if lines else None


def against_wall(bx: float, by: float, field: FieldSpec, wall_m: float) -> bool:
    """Whether a ball at (bx, by) lies within ``wall_m`` of a wall (not the goal mouths)."""
    near_end = field.half_length_m - abs(bx) < wall_m and abs(by) > 0.5 * field.goal_width_m
    return near_end or field.half_width_m - abs(by) < wall_m

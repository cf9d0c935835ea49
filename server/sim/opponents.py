"""The opposition: stationary block layouts (paper §4.2, Figure 8) and a moving "chaser" team.

Figure 8's layout is not in the paper's text; ``stationary`` is our published stand-in and
``stationary-wall`` and ``stationary-spread`` are the two alternatives (docs/simulator.md). The
chaser is a simple moving team for live demos, driven through the same firmware as ours.
"""

from __future__ import annotations

import math

from server.field import FieldSpec
from server.radio.frame import RadioFrame, RobotEntry
from server.sim.physics import Pose
from server.world import Command

Point = tuple[float, float]

# Block centres in metres (field frame; the opponent goal is at +x). Each layout keeps the
# centre circle, our kick-off spots and the free-ball spots clear by at least 0.2 m.
BLOCK_LAYOUTS: dict[str, tuple[Point, ...]] = {
    # A keeper just off the goal's centre, two backs and two forwards: a typical '98 team.
    "stationary": ((1.22, 0.08), (0.90, 0.22), (0.90, -0.22), (0.35, 0.45), (0.35, -0.45)),
    # A defensive wall of three across the penalty area and two in midfield.
    "stationary-wall": ((0.95, -0.30), (0.95, 0.0), (0.95, 0.30), (0.40, -0.20), (0.40, 0.20)),
    # Spread over both halves, two of them in our half.
    "stationary-spread": (
        (1.15, -0.12),
        (0.60, 0.15),
        (0.15, -0.50),
        (-0.30, 0.62),
        (-0.65, -0.10),
    ),
    "none": (),
}
MOVING_LAYOUTS = ("chaser",)
LAYOUTS: tuple[str, ...] = (*BLOCK_LAYOUTS, *MOVING_LAYOUTS)

# The opposition's kick-off spots: our formation mirrored (their goal at +x).
CHASER_KICKOFF: tuple[Point, ...] = (
    (1.22, 0.0),
    (0.90, 0.0),
    (0.40, -0.35),
    (0.40, 0.35),
    (0.25, 0.0),
)


def _mm(value_m: float) -> int:
    return min(max(round(value_m * 1000.0), -32767), 32767)


class ChaserTeam:
    """A simple moving opposition: a goalie on its line, the nearest robot chasing the ball to
    our goal, the next one backing it up, the rest holding their spots.
    """

    def __init__(self, field: FieldSpec) -> None:
        self.field = field
        self._seq = 0
        self._chaser: int | None = None

    def frame(
        self, poses: list[Pose], home_xy: list[Point], ball: Point | None, t_ms: int
    ) -> RadioFrame:
        """The frame the opposition's host would broadcast to its robots (ids 0..n-1)."""
        fld = self.field
        entries = []
        order = list(range(1, len(poses)))
        if ball is not None and order:
            order.sort(key=lambda i: math.hypot(poses[i].x_m - ball[0], poses[i].y_m - ball[1]))
            # Hysteresis: keep the chaser unless another is clearly nearer.
            if self._chaser in order:
                current = self._chaser
                best = order[0]
                d_cur = math.hypot(poses[current].x_m - ball[0], poses[current].y_m - ball[1])
                d_best = math.hypot(poses[best].x_m - ball[0], poses[best].y_m - ball[1])
                if d_best > d_cur - 0.1:
                    order.remove(current)
                    order.insert(0, current)
            self._chaser = order[0]
        for i, pose in enumerate(poses):
            cmd, target = Command.GOTO, CHASER_KICKOFF[i % len(CHASER_KICKOFF)]
            if ball is not None and i == 0:
                target = (fld.half_length_m - 0.1, min(max(ball[1], -0.2), 0.2))
            elif ball is not None and order and i == order[0]:
                cmd, target = Command.KICK, fld.home_goal_m
            elif ball is not None and len(order) > 1 and i == order[1]:
                target = (min(ball[0] + 0.35, fld.half_length_m - 0.35), -0.5 * ball[1])
            entries.append(
                RobotEntry(
                    i,
                    cmd,
                    _mm(pose.x_m),
                    _mm(pose.y_m),
                    round(math.remainder(pose.theta_rad, 2 * math.pi) * 1000.0),
                    _mm(target[0]),
                    _mm(target[1]),
                )
            )
        self._seq = (self._seq + 1) % 0x10000
        return RadioFrame(
            seq=self._seq,
            t_ms=t_ms % 0x100000000,
            halt_all=False,
            ball_mm=None if ball is None else (_mm(ball[0]), _mm(ball[1])),
            robots=tuple(entries),
            opponents_mm=tuple((_mm(x), _mm(y)) for x, y in home_xy),
        )

    def reset(self) -> None:
        self._chaser = None

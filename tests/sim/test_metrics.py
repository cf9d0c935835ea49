"""Locked robots are counted per deadlock, as an observer would: a stall backoff and retry at
the same place is the same lock, a restart that does not move a robot does not free it, and a
lock elsewhere or later is a new one."""

from __future__ import annotations

import numpy as np

from server.sim.engine import Match, MatchConfig
from server.sim.metrics import Metrics

FRAME_S = 0.04


class _Robot:
    """One home robot fed to ``Metrics`` frame by frame (the other four stand free)."""

    def __init__(self) -> None:
        self.metrics = Metrics(5)
        self.clock_s = 0.0

    def hold(self, x_m: float, y_m: float, seconds: float, *, pushing: bool = True) -> None:
        for _ in range(round(seconds / FRAME_S)):
            self.clock_s += FRAME_S
            self.metrics.sample(
                self.clock_s,
                FRAME_S,
                [(x_m, y_m)] + [(-1.0, 0.5 - 0.25 * i) for i in range(4)],
                [pushing, False, False, False, False],
                [pushing, False, False, False, False],
                (0.0, 0.0),
                [],
            )


def test_pushing_still_against_a_block_for_two_seconds_is_one_lock() -> None:
    robot = _Robot()
    robot.hold(0.75, 0.3, 1.8)
    assert robot.metrics.locked_robots == 0
    robot.hold(0.75, 0.3, 3.0)
    assert robot.metrics.locked_robots == 1
    assert 2.5 < robot.metrics.locked_time_s < 3.0


def test_backing_off_and_pushing_again_at_the_same_place_is_the_same_lock() -> None:
    robot = _Robot()
    for _ in range(4):  # the firmware's stall backoff: 10 cm back, then into the block again
        robot.hold(0.75, 0.3, 2.6)
        robot.hold(0.65, 0.3, 0.4, pushing=False)
    assert robot.metrics.locked_robots == 1


def test_a_lock_elsewhere_or_long_after_is_a_new_lock() -> None:
    robot = _Robot()
    robot.hold(0.75, 0.3, 2.5)
    robot.hold(0.20, -0.3, 2.5)  # driven off to another block
    assert robot.metrics.locked_robots == 2
    robot.hold(0.75, 0.3, 6.0, pushing=False)  # free for 6 s, then back at the first place
    robot.hold(0.75, 0.3, 2.5)
    assert robot.metrics.locked_robots == 3


def test_a_robot_left_where_it_was_by_a_free_ball_stays_in_its_lock() -> None:
    # A free ball moves only the robots near the ball: the one pushing a block elsewhere is
    # still pushing it when play resumes, and that is still the one lock.
    match = Match(MatchConfig(), None, np.random.default_rng(0))
    robot = _Robot()
    robot.metrics = match.metrics
    robot.hold(0.75, 0.3, 3.0)
    match.free_ball()
    robot.hold(0.75, 0.3, 3.0)
    assert match.metrics.locked_robots == 1

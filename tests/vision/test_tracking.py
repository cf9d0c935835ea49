"""Tracking rules on hand-made sightings: identity from the start file, impossible jumps,
stale and lost objects, duplicate and out-of-order frames, time jumps."""

from __future__ import annotations

import math

import pytest

from server.vision.identify import Detections, Sighting
from server.vision.tracking import FrameStatus, Tracker, TrackerParams
from server.world import HomeRobot, Role, WorldState

MS = 1_000_000
START = WorldState(
    None,
    (
        HomeRobot(7, -1.0, 0.0, 0.0, Role.GOALIE),
        HomeRobot(3, 0.0, 0.3, 0.0, Role.CENTRE),
    ),
)


def seen(*xy: tuple[float, float], theta: float = math.nan) -> tuple[Sighting, ...]:
    return tuple(Sighting(x, y, 0.0, 0.0, theta) for x, y in xy)


def frame(
    home: tuple[Sighting, ...] = (),
    opponents: tuple[Sighting, ...] = (),
    balls: tuple[Sighting, ...] = (),
) -> Detections:
    return Detections(balls=balls, home=home, opponents=opponents)


def test_ids_and_roles_come_from_the_start_file_by_nearest_location() -> None:
    tracker = Tracker(START)
    assert tracker.world().home == ()  # not seen yet
    tracker.update(0, frame(seen((0.02, 0.31), (-0.98, 0.01), theta=1.0)))
    home = {r.id: r for r in tracker.world().home}
    assert home[3].role is Role.CENTRE and home[3].x_m == pytest.approx(0.02)
    assert home[7].role is Role.GOALIE and home[7].theta_rad == pytest.approx(1.0)


def test_velocity_is_estimated_and_heading_kept_when_its_marker_is_missing() -> None:
    tracker = Tracker(START)
    for i in range(30):
        tracker.update(
            i * 16 * MS, frame(seen((-1.0 + 0.016 * i, 0.0), theta=0.5 if i < 10 else math.nan))
        )
    robot = tracker.world().robot(7)
    assert robot is not None
    assert robot.vx_mps == pytest.approx(1.0, abs=0.05) and abs(robot.vy_mps) < 0.05
    assert robot.theta_rad == pytest.approx(0.5)


def test_a_jump_implying_an_impossible_speed_is_rejected() -> None:
    tracker = Tracker(START)
    tracker.update(0, frame(seen((-1.0, 0.0), (0.0, 0.3))))
    tracker.update(16 * MS, frame(seen((-1.0, 0.0), (0.0, 0.3))))
    # Robot 3's marker "appears" 1 m away one frame later: 60 m/s. Rejected; 3 coasts.
    tracker.update(32 * MS, frame(seen((-1.0, 0.0), (1.0, 0.3))))
    robot = tracker.world().robot(3)
    assert robot is not None and robot.x_m == pytest.approx(0.0, abs=0.01)
    assert robot.age_ns == 16 * MS


def test_unseen_objects_go_stale_then_leave_after_a_second() -> None:
    tracker = Tracker(START)
    opponent, ball = seen((0.5, 0.5)), seen((0.1, 0.1))
    for i in range(3):
        tracker.update(i * 16 * MS, frame(seen((-1.0, 0.0), (0.0, 0.3)), opponent, ball))
    last_seen = 32 * MS
    tracker.update(last_seen + 900 * MS, frame())
    world = tracker.world()
    assert [r.age_ns for r in world.home] == [900 * MS, 900 * MS]
    assert world.ball is not None and world.ball.age_ns == 900 * MS
    assert world.opponents[0].age_ns == 900 * MS
    tracker.update(last_seen + 1100 * MS, frame())
    world = tracker.world()
    assert world.home == () and world.ball is None and world.opponents == ()
    assert tracker.home_ages_ns() == {7: None, 3: None}


def test_lost_robots_are_reacquired_by_last_known_location() -> None:
    tracker = Tracker(START)
    tracker.update(0, frame(seen((-1.0, 0.0), (0.0, 0.3))))
    tracker.update(2000 * MS, frame(seen((0.05, 0.25), (-0.9, -0.1))))
    home = {r.id: r for r in tracker.world().home}
    assert home[7].x_m == pytest.approx(-0.9) and home[3].x_m == pytest.approx(0.05)


def test_one_frame_clutter_is_not_kept() -> None:
    tracker = Tracker(START)
    tracker.update(0, frame(opponents=seen((0.5, 0.5))))
    assert len(tracker.world().opponents) == 1  # reported in its own frame
    tracker.update(16 * MS, frame())
    assert tracker.world().opponents == ()


def test_a_confirmed_ball_beats_a_one_frame_orange_blob() -> None:
    tracker = Tracker(START)
    for i in range(5):
        tracker.update(i * 16 * MS, frame(balls=seen((0.1 + 0.01 * i, 0.0))))
    tracker.update(80 * MS, frame(balls=seen((1.2, -0.6))))  # a stray orange shirt
    ball = tracker.world().ball
    assert ball is not None and ball.x_m == pytest.approx(0.15, abs=0.02)


def test_duplicate_and_out_of_order_frames_are_ignored() -> None:
    tracker = Tracker(START)
    tracker.update(100 * MS, frame(seen((-1.0, 0.0))))
    before = tracker.world()
    assert tracker.update(100 * MS, frame(seen((-0.9, 0.0)))) is FrameStatus.IGNORED
    assert tracker.update(90 * MS, frame(seen((-0.9, 0.0)))) is FrameStatus.IGNORED
    assert tracker.world() == before


def test_a_jump_in_time_resets_motion_but_keeps_identity() -> None:
    tracker = Tracker(START)
    for i in range(10):
        tracker.update(
            i * 16 * MS, frame(seen((-1.0 + 0.016 * i, 0.0), (0.0, 0.3)), balls=seen((0.2, 0.2)))
        )
    status = tracker.update(60_000 * MS, frame(seen((-0.8, 0.05), (0.05, 0.3))))
    assert status is FrameStatus.RESET
    world = tracker.world()
    assert {r.id: round(r.x_m, 2) for r in world.home} == {7: -0.8, 3: 0.05}
    assert all(r.vx_mps == 0.0 for r in world.home) and world.ball is None
    # Time running backwards by more than the jump limit (a restarted source) resets too.
    assert tracker.update(5 * MS, frame(seen((-0.8, 0.05)))) is FrameStatus.RESET


def test_without_a_start_file_ids_run_from_the_home_goal() -> None:
    tracker = Tracker()
    tracker.update(0, frame(seen((0.5, 0.0), (-1.2, 0.0), (0.0, 0.2))))
    home = tracker.world().home
    assert [(r.id, r.role) for r in sorted(home, key=lambda r: r.x_m)] == [
        (0, Role.GOALIE),
        (1, Role.DEFENDER),
        (2, Role.LEFT_WING),
    ]


def test_parameters_are_validated() -> None:
    with pytest.raises(ValueError, match="keep_robot_ns"):
        TrackerParams(keep_robot_ns=0)

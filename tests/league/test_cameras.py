"""Several cameras: a robot in the overlap of two cameras is one robot, wherever it is."""

from __future__ import annotations

import math

import pytest

from server.league.view import TeamColour
from server.league.vision import LeagueVision
from tests.league import packets

T0 = 5_000_000_000


def test_a_robot_seen_by_two_cameras_is_one_robot() -> None:
    vision = LeagueVision(TeamColour.YELLOW)
    for i in range(10):
        t = 1_700_000_000.0 + i / 60
        # Camera 0 covers x < 0.3 m, camera 1 x > -0.3 m: robot 4 and the ball sit in the overlap,
        # each camera seeing them a few millimetres apart (calibration differs).
        vision.feed(
            packets.detection(
                camera=0,
                frame=i,
                t_capture=t,
                balls=[(100.0, 50.0)],
                yellow=[(4, 0.0, 0.0, 0.1), (1, -2000.0, 0.0, 0.0)],
                blue=[(2, 200.0, 300.0, 0.0)],
            ),
            T0 + i * 16_000_000,
        )
        vision.feed(
            packets.detection(
                camera=1,
                frame=i,
                t_capture=t + 0.004,
                balls=[(108.0, 46.0)],
                yellow=[(4, 10.0, -6.0, 0.12), (5, 2000.0, 0.0, 0.0)],
                blue=[(2, 206.0, 296.0, 0.0)],
            ),
            T0 + i * 16_000_000 + 4_000_000,
        )
        vision.step()
    world = vision.world()
    assert [r.id for r in world.home] == [1, 4, 5]
    robot = world.robot(4)
    assert robot is not None
    assert (robot.x_m, robot.y_m) == pytest.approx((0.005, -0.003), abs=0.004)
    assert math.isclose(robot.theta_rad, 0.11, abs_tol=0.02)
    assert len(world.opponents) == 1
    assert world.ball is not None
    assert (world.ball.x_m, world.ball.y_m) == pytest.approx((0.104, 0.048), abs=0.005)


def test_a_camera_gone_quiet_does_not_keep_its_old_view() -> None:
    vision = LeagueVision(TeamColour.YELLOW)
    vision.feed(packets.detection(camera=0, yellow=[(1, 0.0, 0.0, 0.0)]), T0)
    for i in range(1, 6):  # camera 1 goes on alone: camera 0's frame is older than the window
        vision.feed(
            packets.detection(camera=1, frame=i, t_capture=1_700_000_000.0 + i / 60, yellow=[]),
            T0 + i * 16_000_000,
        )
    merged = vision.merger.take()
    assert merged is not None and merged.cameras == 1 and merged.yellow == ()

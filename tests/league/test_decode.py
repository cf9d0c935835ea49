"""Golden league packets decode to the expected world; bad packets are counted and dropped."""

from __future__ import annotations

import math
import random

import pytest

from server.league.view import LeagueView, TeamColour
from server.league.vision import LeagueVision
from server.world import Role
from tests.league import packets

T0 = 1_000_000_000_000  # our monotonic clock at the first packet (ns)


def _world_after(vision: LeagueVision, *datagrams: bytes, period_ns: int = 16_000_000):
    for i, data in enumerate(datagrams):
        vision.feed(data, T0 + i * period_ns)
        vision.step()
    return vision.world()


def test_golden_packet_decodes_to_metres_in_our_frame_with_ids() -> None:
    vision = LeagueVision(TeamColour.YELLOW)
    frames = [
        packets.detection(
            frame=i,
            t_capture=1_700_000_000.0 + i / 60,
            balls=[(1500.0, -750.0)],
            yellow=[(3, -2000.0, 1000.0, 0.5), (7, 500.0, -300.0, -1.0)],
            blue=[(3, 2500.0, 0.0, math.pi)],
        )
        for i in range(3)
    ]
    world = _world_after(vision, packets.geometry(), *frames)
    assert [r.id for r in world.home] == [3, 7]
    r3, r7 = world.home
    assert (r3.x_m, r3.y_m, r3.theta_rad) == pytest.approx((-2.0, 1.0, 0.5), abs=1e-3)
    assert (r7.x_m, r7.y_m, r7.theta_rad) == pytest.approx((0.5, -0.3, -1.0), abs=1e-3)
    assert world.ball is not None
    assert (world.ball.x_m, world.ball.y_m) == pytest.approx((1.5, -0.75), abs=1e-3)
    assert [(o.x_m, o.y_m) for o in world.opponents] == [pytest.approx((2.5, 0.0), abs=1e-3)]
    assert (world.field.length_m, world.field.width_m, world.field.goal_width_m) == (12, 9, 1.8)
    assert {r.role for r in world.home} == {Role.GOALIE, Role.DEFENDER}
    assert vision.counts.decoded == 4 and vision.counts.dropped_total == 0


def test_blue_home_with_blue_defending_positive_x_turns_the_frame() -> None:
    """Blue at league +x: our home goal (-x) is league +x, so the frame turns half a turn."""
    vision = LeagueVision(TeamColour.BLUE)
    assert vision.set_side(blue_on_positive_half=True)
    frames = [
        packets.detection(
            frame=i,
            t_capture=1_700_000_000.0 + i / 60,
            balls=[(1000.0, 200.0)],
            blue=[(1, 5500.0, 400.0, 0.0)],  # next to our goal, facing league +x (our goal)
            yellow=[(0, -1000.0, 0.0, 0.0)],
        )
        for i in range(3)
    ]
    world = _world_after(vision, *frames)
    robot = world.home[0]
    assert robot.id == 1
    assert (robot.x_m, robot.y_m) == pytest.approx((-5.5, -0.4), abs=1e-3)
    assert abs(abs(robot.theta_rad) - math.pi) < 1e-3
    assert world.ball is not None and (world.ball.x_m, world.ball.y_m) == pytest.approx(
        (-1.0, -0.2)
    )
    assert (world.opponents[0].x_m, world.opponents[0].y_m) == pytest.approx((1.0, 0.0), abs=1e-3)


@pytest.mark.parametrize(
    ("colour", "blue_on_positive", "flip"),
    [
        (TeamColour.YELLOW, None, False),
        (TeamColour.YELLOW, True, False),
        (TeamColour.YELLOW, False, True),
        (TeamColour.BLUE, True, True),
        (TeamColour.BLUE, False, False),
    ],
)
def test_the_side_follows_the_referee(colour: TeamColour, blue_on_positive, flip: bool) -> None:
    assert LeagueView.for_side(colour, blue_on_positive).flip is flip


def _missing_required() -> bytes:
    # A detection frame with only its frame number: t_capture, t_sent and camera_id missing.
    return b"\x0a\x02\x08\x01"


def _wrong_wire_type() -> bytes:
    # Field 1 (detection, a message) sent as a varint: protobuf keeps it as an unknown field.
    return b"\x08\x05"


def test_bad_packets_are_counted_and_dropped_never_fatal() -> None:
    vision = LeagueVision(TeamColour.YELLOW)
    good = packets.detection(yellow=[(0, 0.0, 0.0, 0.0)])
    rng = random.Random(4)
    randoms = [bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200))) for _ in range(50)]
    cut = good[: len(good) // 2]
    for data in (_missing_required(), _wrong_wire_type(), cut, b"", *randoms):
        assert vision.feed(data, T0) is None
    assert vision.counts.dropped_total == 54 and vision.counts.decoded == 0
    assert vision.counts.dropped["missing_fields"] >= 1
    assert vision.counts.dropped["empty"] >= 1
    assert vision.counts.last_error
    assert vision.feed(good, T0 + 1) is not None
    vision.step()
    assert [r.id for r in vision.world().home] == [0]
    assert vision.counts.received == vision.counts.decoded + vision.counts.dropped_total

"""League vision and the referee over real UDP sockets (multicast on the loopback interface), and
our own vision out read back as league packets."""

from __future__ import annotations

import socket
import time
from collections.abc import Callable

import pytest

from server.errors import UserError
from server.league.net import Endpoint, UdpReceiver, UdpSender, parse_endpoint
from server.league.out import SslOut
from server.league.referee import Gate
from server.league.source import LeagueSource
from server.league.view import LeagueView, TeamColour
from server.league.vision import LeagueVision
from server.vision.tracking import FrameStatus
from server.world import Ball, HomeRobot, Opponent, Role, WorldState
from tests.league import packets

LOOPBACK = "127.0.0.1"


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind((LOOPBACK, 0))
        return int(s.getsockname()[1])


def _until(check: Callable[[], bool], timeout_s: float = 3.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not check():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.01)


@pytest.mark.parametrize("group", ["224.5.23.2", LOOPBACK])
def test_vision_and_referee_arrive_over_udp(group: str) -> None:
    vision_ep = Endpoint(group, _free_port())
    referee_ep = Endpoint("224.5.23.1" if group != LOOPBACK else LOOPBACK, _free_port())
    source = LeagueSource(vision_ep, TeamColour.BLUE, referee=referee_ep, interface=LOOPBACK)
    vision_tx = UdpSender(vision_ep, interface=LOOPBACK)
    referee_tx = UdpSender(referee_ep, interface=LOOPBACK)
    try:
        referee_tx.send(packets.referee("HALT", blue_on_positive=True, blue_goalie=2))
        for i in range(4):
            vision_tx.send(
                packets.detection(
                    frame=i,
                    t_capture=1_700_000_000.0 + i / 60,
                    blue=[(2, 4000.0, 0.0, 0.0), (5, 1000.0, -1000.0, 0.0)],
                    yellow=[(1, -500.0, 0.0, 0.0)],
                    balls=[(0.0, 0.0)],
                )
            )
            vision_tx.send(b"not a packet")

        def arrived() -> bool:
            source.read()
            return source.vision.counts.received >= 8 and source.referee is not None

        _until(arrived)
        result = source.see()
        assert result.status is not FrameStatus.COASTED and result.error is None
        world = result.world
        assert [r.id for r in world.home] == [2, 5]
        goalie = world.robot(2)
        assert goalie is not None and goalie.role is Role.GOALIE  # the referee's goalkeeper
        assert (goalie.x_m, goalie.y_m) == pytest.approx((-4.0, 0.0), abs=1e-3)  # blue at +x
        assert source.gate is Gate.HALT
        assert source.vision.counts.dropped["corrupt"] == 4
        assert ("referee", "HALT: halt (NORMAL_FIRST_HALF)") in source.take_events()
        assert source.see().status is FrameStatus.COASTED  # nothing new came
    finally:
        source.close()
        vision_tx.close()
        referee_tx.close()


def test_our_vision_out_reads_back_as_league_packets() -> None:
    endpoint = Endpoint("224.5.23.2", _free_port())
    receiver = UdpReceiver(endpoint, interface=LOOPBACK)
    out = SslOut(endpoint, LeagueView(TeamColour.YELLOW, flip=True), interface=LOOPBACK)
    world = WorldState(
        Ball(0.3, -0.2),
        (HomeRobot(0, -1.2, 0.1, 0.0, Role.GOALIE), HomeRobot(4, 0.5, 0.5, 1.0, Role.CENTRE)),
        (Opponent(1.0, 0.0),),
    )
    try:
        before = time.time()
        for i in range(3):
            out.send(world, time.monotonic_ns() - 5_000_000 + i)
        got: list[bytes] = []

        def arrived() -> bool:
            got.extend(data for _, data in receiver.read())
            return len(got) >= 4

        _until(arrived)
        assert len(got) == 4  # the geometry, then three frames
        reader = LeagueVision(TeamColour.YELLOW)
        reader.set_side(blue_on_positive_half=True)  # yellow at league -x: the frame as it is
        packets_read = [reader.feed(data, time.monotonic_ns()) for data in got]
        assert all(p is not None for p in packets_read)
        frames = [p.detection for p in packets_read if p is not None and p.HasField("detection")]
        assert [f.frame_number for f in frames] == [0, 1, 2]
        assert all(p.source == 1 for p in packets_read if p is not None)  # OTHER
        assert before - 0.1 < frames[0].t_capture < frames[0].t_sent < time.time() + 0.1
        r4 = next(r for r in frames[0].robots_yellow if r.robot_id == 4)
        assert (r4.x, r4.y) == pytest.approx((-500.0, -500.0))  # turned half a turn
        assert reader.field.length_m == pytest.approx(2.74)
    finally:
        out.close()
        receiver.close()


@pytest.mark.parametrize(
    ("text", "expected"),
    [("10006", Endpoint("224.5.23.2", 10006)), ("127.0.0.1:4000", Endpoint("127.0.0.1", 4000))],
)
def test_endpoints_parse(text: str, expected: Endpoint) -> None:
    assert parse_endpoint(text, "224.5.23.2", "--source ssl") == expected


@pytest.mark.parametrize("text", ["", "x:1", "224.5.23.2:", "1.2.3.4:70000", "host:10"])
def test_bad_endpoints_are_one_clear_error(text: str) -> None:
    with pytest.raises(UserError, match="--source ssl"):
        parse_endpoint(text, "224.5.23.2", "--source ssl")

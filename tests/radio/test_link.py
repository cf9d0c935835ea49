"""The serial link over real ptys and a real socket: pacing, stale plans, a lost port, halts."""

from __future__ import annotations

import os
import socket
import threading
import time
from pathlib import Path

import pytest

from server.radio.decoder import FrameDecoder
from server.radio.frame import RadioFrame
from server.radio.interface import RadioLink
from server.radio.link import SerialLink, wire_time_ns
from server.radio.pipe import PipeLink
from server.world import Ball, Command, HomeRobot, Mode, Opponent, Plan, RobotPlan, Role, WorldState
from tests.faults.battery import FaultRecorder
from tests.radio.ptys import PtyEnd

ROLES = (Role.GOALIE, Role.DEFENDER, Role.LEFT_WING, Role.RIGHT_WING, Role.CENTRE)


def world_and_plan(t_ns: int) -> tuple[WorldState, Plan]:
    """Five robots and five opponents (a 98-byte frame), stamped with t_ns."""
    home = tuple(HomeRobot(i, -1.0 + 0.4 * i, 0.1 * i, 0.0, ROLES[i]) for i in range(5))
    world = WorldState(
        ball=Ball(0.1, -0.2),
        home=home,
        opponents=tuple(Opponent(0.2 * i, -0.3) for i in range(5)),
        t_ns=t_ns,
    )
    plan = Plan(
        mode=Mode.ATTACK,
        kicker=4,
        robots=tuple(RobotPlan(r.id, r.role, Command.GOTO, r.x_m + 0.1, r.y_m) for r in home),
    )
    return world, plan


def offer(link: RadioLink, seconds: float, rate_hz: float = 60.0) -> int:
    """Offer fresh plans like a 60 Hz planner; returns how many were offered."""
    count = 0
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        world, plan = world_and_plan(time.monotonic_ns())
        link.send(plan, world)
        count += 1
        time.sleep(1.0 / rate_hz)
    return count


def wait_for(predicate: object, timeout_s: float) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if predicate():  # type: ignore[operator]
            return True
        time.sleep(0.005)
    return False


@pytest.mark.faults
def test_sixty_hz_into_9600_baud_sends_the_newest_plan_without_backlog(
    faults: FaultRecorder,
) -> None:
    """The 9600-baud budget: 60 Hz plans into a link that carries under 10 frames a second."""
    pty = PtyEnd()
    link = SerialLink(pty.slave_path, baud=9600)
    try:
        assert link.wait_up(2.0)
        offered = offer(link, 3.0)
        stopped_ns = time.monotonic_ns()
        stats = link.stats()
        time.sleep(0.3)
        frames = [(t, f) for t, f in pty.snapshot() if not f.halt_all]
    finally:
        link.close()
        pty.close()
    arrivals = [t for t, _ in frames]
    rate = (len(frames) - 1) / ((arrivals[-1] - arrivals[0]) / 1e9)
    # Each frame carries a plan offered at most about two frame times earlier: no queue.
    latencies_s = [(t - _t_ns_of(f, t)) / 1e9 for t, f in frames]
    after_stop = sum(t > stopped_ns + wire_time_ns(98, 9600) * 2 for t in arrivals)
    print(
        f"9600-baud pty: offered {offered} plans in 3 s, {len(frames)} frames on the wire, "
        f"{rate:.2f} frames/s, dropped stale {stats.dropped_stale}, "
        f"max plan age on arrival {max(latencies_s) * 1e3:.0f} ms"
    )
    assert rate <= 10.0
    assert rate > 7.5  # the wire is kept busy, not starved
    assert max(latencies_s) < 0.35
    assert after_stop == 0
    assert stats.dropped_stale >= offered - len(frames) - 2
    assert [f.seq for _, f in frames] == list(range(frames[0][1].seq, frames[-1][1].seq + 1))
    assert 7.5 < stats.frames_per_s <= 10.0
    assert stats.link_up
    assert stats.write_errors == 0
    faults.row(
        "9600-baud budget: 60 Hz plans for 3 s into a real pty",
        offered,
        f"stale plans replaced, never queued (oldest on arrival {max(latencies_s) * 1e3:.0f} ms)",
        "< 350 ms old",
    )


def _t_ns_of(frame: RadioFrame, arrival_ns: int) -> int:
    """The offer time behind a frame: its t_ms unwrapped near the arrival time."""
    base_ms = arrival_ns // 1_000_000
    t_ms = base_ms - ((base_ms - frame.t_ms) % 2**32)
    return t_ms * 1_000_000


@pytest.mark.faults
def test_port_vanishing_and_returning_is_survived(tmp_path: Path) -> None:
    """The radio's port vanishes and returns: reopened, HALT_ALL first."""
    path = tmp_path / "radio0"
    first = PtyEnd()
    os.symlink(first.slave_path, path)
    link = SerialLink(str(path), baud=115200, max_backoff_s=0.5)
    second: PtyEnd | None = None
    try:
        assert link.wait_up(2.0)
        offer(link, 0.5)
        assert any(not f.halt_all for _, f in first.snapshot())
        # The cable is pulled: the device node goes away.
        os.unlink(path)
        first.close()
        offer(link, 1.0)  # the loop keeps running and never sees an exception
        down = link.stats()
        assert not down.link_up
        assert down.write_errors >= 1
        assert down.last_error is not None
        # The cable comes back as a new device behind the same path.
        second = PtyEnd()
        os.symlink(second.slave_path, path)
        back_ns = time.monotonic_ns()
        sender = threading.Thread(target=offer, args=(link, 2.5))
        sender.start()
        assert wait_for(lambda: second is not None and second.first_byte_ns is not None, 2.5)
        reopen_s = ((second.first_byte_ns or 0) - back_ns) / 1e9
        sender.join()
        frames = [f for _, f in second.snapshot()]
        up = link.stats()
    finally:
        link.close()
        first.close()
        if second is not None:
            second.close()
    print(f"vanishing port: reopened and first byte {reopen_s * 1e3:.0f} ms after it returned")
    assert reopen_s < 2.0
    assert up.link_up
    assert up.reconnects == 1
    # HALT_ALL first after reopening, then plans again, with consecutive seq numbers.
    assert frames[0].halt_all
    assert frames[1].halt_all
    assert all(r.cmd is Command.HALT for r in frames[0].robots)
    assert not frames[-1].halt_all
    assert frames[-1].entry(0) is not None
    assert [f.seq for f in frames] == list(range(frames[0].seq, frames[0].seq + len(frames)))


def test_halt_and_close_send_halt_all_over_a_socket_url() -> None:
    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]
    received = bytearray()

    def serve() -> None:
        conn, _ = server.accept()
        with conn:
            while chunk := conn.recv(4096):
                received.extend(chunk)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    link = SerialLink(f"socket://127.0.0.1:{port}", baud=115200)
    try:
        assert link.wait_up(2.0)
        world, plan = world_and_plan(5_000_000)
        link.send(plan, world)
        time.sleep(0.05)
        link.halt()
        time.sleep(0.05)
        link.send(plan, world)
        time.sleep(0.05)
    finally:
        link.close()
        thread.join(2.0)
        server.close()
    frames = FrameDecoder().feed(bytes(received))
    kinds = ["halt" if f.halt_all else "plan" for f in frames]
    assert kinds == ["plan", "halt", "halt", "plan", "halt", "halt"]
    assert frames[0].entry(2) is not None
    assert frames[0].t_ms == 5
    halt = frames[1]
    assert all(r.cmd is Command.HALT for r in halt.robots)
    assert [f.seq for f in frames] == list(range(6))


@pytest.mark.faults
def test_an_unopenable_port_keeps_the_loop_running() -> None:
    link = SerialLink("/nonexistent/radio-device", baud=9600, max_backoff_s=0.05)
    try:
        assert not link.wait_up(0.3)
        world, plan = world_and_plan(0)
        for _ in range(10):
            link.send(plan, world)
        stats = link.stats()
    finally:
        link.close()
    assert not stats.link_up
    assert stats.last_error is not None
    assert "/nonexistent/radio-device" in stats.last_error
    assert stats.frames_sent == 0


@pytest.mark.parametrize("kwargs", [{"baud": 0}, {"halt_repeats": 0}, {"min_backoff_s": 0.0}])
def test_link_arguments_are_validated(kwargs: dict[str, float]) -> None:
    with pytest.raises(ValueError, match=r"baud|halt_repeats|backoff"):
        SerialLink("loop://", **kwargs)  # type: ignore[arg-type]


def test_pipe_link_carries_real_frames_newest_first() -> None:
    link = PipeLink(capacity_frames=2)
    decoder = FrameDecoder()
    for t_ms in (1, 2, 3):
        world, plan = world_and_plan(t_ms * 1_000_000)
        link.send(plan, world)
    frames = decoder.feed(link.read())
    assert [f.t_ms for f in frames] == [2, 3]  # the oldest was dropped, not queued
    assert link.stats().dropped_stale == 1
    assert frames[1].entry(3) is not None
    assert frames[1].entry(3).cmd is Command.GOTO  # type: ignore[union-attr]
    link.halt()
    link.close()
    link.send(plan, world)  # after close: ignored
    tail = decoder.feed(link.read())
    assert [f.halt_all for f in tail] == [True, True]
    assert [f.seq for f in frames + tail] == [1, 2, 3, 4]
    assert not link.stats().link_up


def test_a_bad_plan_is_counted_and_the_link_carries_on() -> None:
    pty = PtyEnd()
    link = SerialLink(pty.slave_path, baud=115200)
    try:
        assert link.wait_up(2.0)
        world, plan = world_and_plan(7_000_000)
        broken = Plan(Mode.ATTACK, None, (RobotPlan(0, Role.GOALIE, "dance", 0.0, 0.0),))  # type: ignore[arg-type]
        link.send(broken, world)
        time.sleep(0.05)
        link.send(plan, world)
        assert wait_for(lambda: len(pty.snapshot()) == 1, 2.0)
        stats = link.stats()
    finally:
        link.close()
        pty.close()
    assert stats.bad_plans == 1
    assert "dance" in (stats.last_error or "")
    assert pty.snapshot()[0][1].t_ms == 7


def test_pipe_link_drives_the_simulated_firmware() -> None:
    from server.sim.firmware import Firmware

    link = PipeLink()
    decoder = FrameDecoder()
    firmware = Firmware(3)
    world, plan = world_and_plan(1_000_000_000)
    link.send(plan, world)
    for frame in decoder.feed(link.read()):
        firmware.receive(frame, 1_000_000_000)
    assert firmware.active_command is Command.GOTO
    link.halt()
    for frame in decoder.feed(link.read()):
        firmware.receive(frame, 1_010_000_000)
    assert firmware.active_command is Command.HALT


def test_a_pipe_with_a_far_end_delivers_every_frame_at_once_and_shows_what_it_wrote() -> None:
    from server.sim.firmware import Firmware

    decoder = FrameDecoder()
    firmware = Firmware(3)
    received: list[RadioFrame] = []

    def robots(data: bytes) -> None:
        for frame in decoder.feed(data):
            firmware.receive(frame, 1_000_000_000)
            received.append(frame)

    link = PipeLink(capacity_frames=2, deliver=robots)
    for t_ms in (1, 2, 3):
        world, plan = world_and_plan(t_ms * 1_000_000)
        link.send(plan, world)
    # Nothing waits in the pipe, so nothing is stale: the robots had every frame, in order.
    assert [f.t_ms for f in received] == [1, 2, 3]
    assert link.stats().dropped_stale == 0 and link.read() == b""
    assert firmware.active_command is Command.GOTO
    shown = link.written()  # the newest frames (capacity 2) went on the air
    assert [f.t_ms for f in FrameDecoder().feed(shown)] == [2, 3]
    assert link.written() == b""
    link.halt()
    assert received[-1].halt_all and firmware.active_command is Command.HALT
    link.close()
    assert [f.halt_all for f in FrameDecoder().feed(link.written())] == [True, True]

"""The whole byte path as with hardware: serial link -> pty -> decoder -> the robot's firmware."""

from __future__ import annotations

import os
import select
import threading
import time
import tty

from server.radio.decoder import FrameDecoder
from server.radio.link import SerialLink
from server.sim.firmware import Firmware
from server.world import Command
from tests.radio.test_link import offer

WATCHDOG_MS = 300
SLACK_MS = 20


class RobotOnPty:
    """A robot's main loop on the far end of a pty: read what waits, decode, receive, update."""

    def __init__(self, robot_id: int) -> None:
        self.master_fd, self.slave_fd = os.openpty()
        tty.setraw(self.slave_fd)
        self.slave_path = os.ttyname(self.slave_fd)
        self.firmware = Firmware(robot_id)
        self.decoder = FrameDecoder()
        self.last_valid_ns: int | None = None
        self.halted_at_ns: int | None = None
        """The first loop time at which the firmware obeyed halt after a valid frame."""
        self.commands: list[Command] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        while not self._stop.is_set():
            ready, _, _ = select.select([self.master_fd], [], [], 0.002)
            now_ns = time.monotonic_ns()
            if ready:
                for frame in self.decoder.feed(os.read(self.master_fd, 4096)):
                    self.firmware.receive(frame, now_ns)
                    if frame.entry(self.firmware.robot_id) is not None:
                        self.last_valid_ns = now_ns
                        self.halted_at_ns = None
            self.firmware.update(now_ns)
            command = self.firmware.active_command
            if not self.commands or self.commands[-1] is not command:
                self.commands.append(command)
            if command is Command.HALT and self.halted_at_ns is None:
                self.halted_at_ns = now_ns

    def close(self) -> None:
        self._stop.set()
        self._thread.join(1.0)
        os.close(self.master_fd)
        os.close(self.slave_fd)


def test_firmware_halts_within_the_watchdog_after_the_last_valid_frame() -> None:
    robot = RobotOnPty(2)
    link = SerialLink(robot.slave_path, baud=9600)
    try:
        assert link.wait_up(2.0)
        offer(link, 1.0)
        assert robot.firmware.active_command is Command.GOTO
        # The planner stops: no new plans, so no more frames (the link never repeats old ones).
        time.sleep(0.6)
        last_ns, halted_ns = robot.last_valid_ns, robot.halted_at_ns
        assert last_ns is not None
        assert halted_ns is not None
        silent_ms = (halted_ns - last_ns) / 1e6
        # HALT_ALL from the host stops it at once, well before any watchdog.
        offer(link, 0.5)
        assert robot.firmware.active_command is Command.GOTO
        halt_sent_ns = time.monotonic_ns()
        link.halt()
        time.sleep(0.25)
        halt_all_ms = ((robot.halted_at_ns or 0) - halt_sent_ns) / 1e6
    finally:
        link.close()
        robot.close()
    print(
        f"firmware watchdog: halted {silent_ms:.1f} ms after the last valid frame; "
        f"HALT_ALL obeyed {halt_all_ms:.1f} ms after halt()"
    )
    assert WATCHDOG_MS <= silent_ms <= WATCHDOG_MS + SLACK_MS
    # At most the frame already on the wire, then the HALT_ALL frame: two 98-byte frame times.
    assert 0 < halt_all_ms < 250
    # (The first frame may beat the robot's first loop, so a leading halt is optional.)
    obeyed = robot.commands[1:] if robot.commands[0] is Command.HALT else robot.commands
    assert obeyed == [Command.GOTO, Command.HALT, Command.GOTO, Command.HALT]

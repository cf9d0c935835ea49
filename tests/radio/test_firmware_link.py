"""The whole byte path as with hardware: serial link -> pty -> decoder -> the robot's firmware.

The bytes travel for real (a serial link writing to a pty, read back and decoded); the robot's
own time is a clock the test sets, as in tests/sim/test_firmware.py, so the watchdog and HALT_ALL
are checked against the firmware's rules, not against how busy the machine is.
"""

from __future__ import annotations

import os
import select
import time
import tty

from server.radio.decoder import FrameDecoder
from server.radio.frame import RadioFrame
from server.radio.link import SerialLink
from server.sim.firmware import Firmware
from server.world import Command
from tests.radio.test_link import world_and_plan

MS = 1_000_000
WATCHDOG_MS = 300


class RobotOnPty:
    """A robot's receiver on the far end of a pty, stepped by the test at times it chooses."""

    def __init__(self, robot_id: int) -> None:
        self.master_fd, self.slave_fd = os.openpty()
        tty.setraw(self.slave_fd)
        self.slave_path = os.ttyname(self.slave_fd)
        self.firmware = Firmware(robot_id)
        self.decoder = FrameDecoder()
        self.commands: list[Command] = []

    def receive(
        self, now_ns: int, *, until_halt: bool = False, wait_s: float = 2.0
    ) -> list[RadioFrame]:
        """Frames that arrive (the first one, or up to a HALT_ALL), each received at ``now_ns``;
        none if nothing comes within ``wait_s``."""
        frames: list[RadioFrame] = []
        deadline = time.monotonic() + wait_s
        while time.monotonic() < deadline:
            ready, _, _ = select.select([self.master_fd], [], [], 0.01)
            if ready:
                for frame in self.decoder.feed(os.read(self.master_fd, 4096)):
                    self.firmware.receive(frame, now_ns)
                    frames.append(frame)
            if frames and (not until_halt or frames[-1].halt_all):
                break
        return frames

    def update(self, now_ns: int) -> Command:
        self.firmware.update(now_ns)
        command = self.firmware.active_command
        if not self.commands or self.commands[-1] is not command:
            self.commands.append(command)
        return command

    def close(self) -> None:
        os.close(self.master_fd)
        os.close(self.slave_fd)


def test_firmware_halts_on_the_watchdog_after_the_last_valid_frame_and_at_once_on_halt() -> None:
    robot = RobotOnPty(2)
    link = SerialLink(robot.slave_path, baud=9600)
    try:
        assert link.wait_up(2.0)
        world, plan = world_and_plan(1_000 * MS)
        link.send(plan, world)
        assert [f.entry(2) is not None for f in robot.receive(0)] == [True]
        assert robot.update(0) is Command.GOTO
        # The planner stops: no new plans, so no more frames (the link never repeats old ones).
        assert robot.receive(10 * MS, wait_s=0.3) == []
        assert robot.update((WATCHDOG_MS - 1) * MS) is Command.GOTO
        assert robot.update((WATCHDOG_MS + 1) * MS) is Command.HALT  # the watchdog ran out
        # Plans again: the robot obeys; then HALT_ALL from the host stops it at once.
        world, plan = world_and_plan(2_000 * MS)
        link.send(plan, world)
        assert robot.receive(400 * MS)
        assert robot.update(400 * MS) is Command.GOTO
        link.halt()
        frames = robot.receive(420 * MS, until_halt=True)
        # At most the frame already on the wire goes ahead of the HALT_ALL frame.
        assert frames and frames[-1].halt_all and len(frames) <= 2
        assert robot.update(420 * MS) is Command.HALT  # well before any watchdog
    finally:
        link.close()
        robot.close()
    assert robot.commands == [Command.GOTO, Command.HALT, Command.GOTO, Command.HALT]

"""Radio frame v1 (DESIGN.md §5, docs/radio.md): the values on the wire, in wire units.

The codec (encode and decode side by side) lives in this module too; firmware consumes
``RadioFrame`` values exactly as decoded from bytes, so the simulator's robots and real robots
see the same thing.
"""

from __future__ import annotations

from dataclasses import dataclass

from server.world import Command

VERSION = 1
FLAG_HALT_ALL = 0x01
BALL_UNSEEN_MM = -32768


@dataclass(frozen=True, slots=True)
class RobotEntry:
    """One robot's slot in a frame: its pose as vision saw it and its command, in mm/mrad."""

    id: int
    cmd: Command
    x_mm: int
    y_mm: int
    theta_mrad: int
    target_x_mm: int
    target_y_mm: int


@dataclass(frozen=True, slots=True)
class RadioFrame:
    seq: int
    t_ms: int
    halt_all: bool
    ball_mm: tuple[int, int] | None
    """None when the ball is not seen (both coordinates -32768 on the wire)."""
    robots: tuple[RobotEntry, ...]
    opponents_mm: tuple[tuple[int, int], ...]
    version: int = VERSION

    def entry(self, robot_id: int) -> RobotEntry | None:
        return next((robot for robot in self.robots if robot.id == robot_id), None)

"""The frames behind the golden files (tests/radio/golden/), shared by tests and the docs check."""

from __future__ import annotations

from pathlib import Path

from server.radio.frame import RadioFrame, RobotEntry
from server.world import Command

GOLDEN_DIR = Path(__file__).parent / "golden"

# Five robots and five opponents, as in a match. seq 0x0100 puts a 0x00 in the payload, so the
# example shows COBS at work.
MATCH_5V5 = RadioFrame(
    seq=0x0100,
    t_ms=123456,
    halt_all=False,
    ball_mm=(100, -200),
    robots=(
        RobotEntry(0, Command.GOTO, -1250, 0, 0, -1300, 50),
        RobotEntry(1, Command.GOTO, -600, 300, 785, -500, 250),
        RobotEntry(2, Command.HALT, -300, -350, -1571, -300, -350),
        RobotEntry(3, Command.KICK, 50, -180, 3142, 1370, -200),
        RobotEntry(4, Command.GOTO, 400, 420, -3141, 600, 400),
    ),
    opponents_mm=((500, 300), (900, -100), (-200, 0), (1200, 250), (1300, -600)),
)

# HALT_ALL with the ball unseen and one robot: the sentinel and the flag.
HALT_UNSEEN = RadioFrame(
    seq=65535,
    t_ms=4294967295,
    halt_all=True,
    ball_mm=None,
    robots=(RobotEntry(7, Command.HALT, 10, -20, 1000, 10, -20),),
    opponents_mm=(),
)

GOLDEN: dict[str, RadioFrame] = {
    "frame_v1_5v5.bin": MATCH_5V5,
    "frame_v1_halt_unseen.bin": HALT_UNSEEN,
}

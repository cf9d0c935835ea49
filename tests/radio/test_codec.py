"""Frame v1 codec: golden bytes, the independent decoder, round trips and frame_from_plan."""

from __future__ import annotations

import math
import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from server.radio.cobs import CobsError, cobs_decode, cobs_encode
from server.radio.frame import (
    FrameError,
    RadioFrame,
    RobotEntry,
    crc16,
    decode,
    encode,
    encode_payload,
    frame_from_plan,
    halt_frame,
    halted,
)
from server.world import Ball, Command, HomeRobot, Mode, Opponent, Plan, RobotPlan, Role, WorldState
from tests.radio.golden_frames import GOLDEN, GOLDEN_DIR, MATCH_5V5
from tests.radio.independent import crc16_ccitt_false, decode_wire_frame

CMD_CODE = {Command.HALT: 0, Command.GOTO: 1, Command.KICK: 2}

i16 = st.integers(-32768, 32767)
robot_entries = st.builds(
    RobotEntry,
    id=st.integers(0, 255),
    cmd=st.sampled_from(list(Command)),
    x_mm=i16,
    y_mm=i16,
    theta_mrad=i16,
    target_x_mm=i16,
    target_y_mm=i16,
)
frames = st.builds(
    RadioFrame,
    seq=st.integers(0, 0xFFFF),
    t_ms=st.integers(0, 0xFFFFFFFF),
    halt_all=st.booleans(),
    ball_mm=st.none() | st.tuples(st.integers(-32767, 32767), st.integers(-32767, 32767)),
    robots=st.lists(robot_entries, max_size=12, unique_by=lambda r: r.id).map(tuple),
    opponents_mm=st.lists(st.tuples(i16, i16), max_size=12).map(tuple),
)


def _as_independent(frame: RadioFrame) -> dict[str, object]:
    """What the independent decoder should read for ``frame``."""
    return {
        "version": 1,
        "halt_all": frame.halt_all,
        "flags": 1 if frame.halt_all else 0,
        "seq": frame.seq,
        "t_ms": frame.t_ms,
        "ball": frame.ball_mm,
        "robots": [
            {
                "id": r.id,
                "cmd": CMD_CODE[r.cmd],
                "x_mm": r.x_mm,
                "y_mm": r.y_mm,
                "theta_mrad": r.theta_mrad,
                "target_x_mm": r.target_x_mm,
                "target_y_mm": r.target_y_mm,
            }
            for r in frame.robots
        ],
        "opponents": list(frame.opponents_mm),
    }


@pytest.mark.parametrize("name", sorted(GOLDEN))
def test_golden_bytes(name: str) -> None:
    wire = (GOLDEN_DIR / name).read_bytes()
    assert encode(GOLDEN[name]) == wire
    assert decode(wire) == GOLDEN[name]
    assert decode_wire_frame(wire) == _as_independent(GOLDEN[name])


def test_five_a_side_sizes_match_the_spec() -> None:
    assert len(encode_payload(MATCH_5V5)) == 94
    assert len(encode(MATCH_5V5)) == 98


def test_crc_is_ccitt_false() -> None:
    # The catalogue check value of CRC-16/CCITT-FALSE.
    assert crc16(b"123456789") == 0x29B1 == crc16_ccitt_false(b"123456789")


@settings(max_examples=1000, deadline=None)
@given(frames)
def test_round_trip_and_independent_decoder(frame: RadioFrame) -> None:
    wire = encode(frame)
    assert decode(wire) == frame
    assert wire[-1] == 0
    assert 0 not in wire[:-1]
    assert decode_wire_frame(wire) == _as_independent(frame)


def test_largest_frame_round_trips() -> None:
    # 255 robots and opponents: a payload of 4094 bytes, many 254-byte COBS blocks.
    frame = RadioFrame(
        seq=1,
        t_ms=2,
        halt_all=False,
        ball_mm=(1, 1),
        robots=tuple(RobotEntry(i, Command.KICK, i + 1, 257, -1, 300, 1) for i in range(255)),
        opponents_mm=tuple((i + 1, -i - 1) for i in range(255)),
    )
    wire = encode(frame)
    assert decode(wire) == frame
    assert decode_wire_frame(wire) == _as_independent(frame)


@pytest.mark.parametrize(
    ("data", "stuffed"),
    [
        (b"", b"\x01"),
        (b"\x00", b"\x01\x01"),
        (b"\x00\x00", b"\x01\x01\x01"),
        (b"\x11\x22\x00\x33", b"\x03\x11\x22\x02\x33"),
        (b"\x11\x22\x33\x44", b"\x05\x11\x22\x33\x44"),
        (b"\x11\x00\x00\x00", b"\x02\x11\x01\x01\x01"),
        (bytes(range(1, 255)), b"\xff" + bytes(range(1, 255))),
        (bytes(range(255)), b"\x01\xff" + bytes(range(1, 255))),
        (bytes(range(1, 256)), b"\xff" + bytes(range(1, 255)) + b"\x02\xff"),
        (bytes(range(2, 256)) + b"\x00", b"\xff" + bytes(range(2, 256)) + b"\x01\x01"),
        (bytes(range(3, 256)) + b"\x00\x01", b"\xfe" + bytes(range(3, 256)) + b"\x02\x01"),
    ],
)
def test_cobs_reference_vectors(data: bytes, stuffed: bytes) -> None:
    assert cobs_encode(data) == stuffed
    assert cobs_decode(stuffed) == data


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=1200))
def test_cobs_round_trip(data: bytes) -> None:
    stuffed = cobs_encode(data)
    assert 0 not in stuffed
    assert len(stuffed) <= len(data) + len(data) // 254 + 1
    assert cobs_decode(stuffed) == data


@pytest.mark.parametrize("body", [b"", b"\x05\x11\x22", b"\x02\x00", b"\x00"])
def test_cobs_rejects_invalid_bodies(body: bytes) -> None:
    with pytest.raises(CobsError):
        cobs_decode(body)


def _wire(payload: bytes) -> bytes:
    return cobs_encode(payload + struct.pack(">H", crc16_ccitt_false(payload))) + b"\x00"


def _payload(
    version: int = 1, flags: int = 0, ball: tuple[int, int] = (0, 0), robot: bytes = b""
) -> bytes:
    n = len(robot) // 12
    return struct.pack("<BBHIhhB", version, flags, 5, 6, *ball, n) + robot + b"\x00"


@pytest.mark.parametrize(
    ("payload", "message"),
    [
        (_payload(version=2), "version 2"),
        (_payload(flags=0x82), "reserved flag"),
        (_payload(ball=(-32768, 5)), "half a ball-unseen sentinel"),
        (_payload(robot=struct.pack("<BBhhhhh", 3, 9, 0, 0, 0, 0, 0)), "unknown cmd 9"),
        (_payload(robot=struct.pack("<BBhhhhh", 3, 0, 0, 0, 0, 0, 0) * 2), "unique"),
        (_payload() + b"\x01", "but 0 robots and 0 opponents need 14"),
        (_payload()[:-1], "too short"),
    ],
)
def test_decode_names_the_problem(payload: bytes, message: str) -> None:
    with pytest.raises(FrameError, match=message):
        decode(_wire(payload))


def test_decode_rejects_a_bad_crc() -> None:
    payload = encode_payload(MATCH_5V5)
    wire = cobs_encode(payload + struct.pack(">H", crc16(payload) ^ 1)) + b"\x00"
    with pytest.raises(FrameError, match="CRC mismatch"):
        decode(wire)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"seq": 65536},
        {"t_ms": -1},
        {"ball_mm": (-32768, 0)},
        {"robots": (RobotEntry(1, Command.HALT, 0, 0, 0, 0, 0),) * 2},
        {"opponents_mm": ((40000, 0),)},
    ],
)
def test_frame_values_are_validated(kwargs: dict[str, object]) -> None:
    base: dict[str, object] = {
        "seq": 0,
        "t_ms": 0,
        "halt_all": False,
        "ball_mm": None,
        "robots": (),
        "opponents_mm": (),
    }
    with pytest.raises(ValueError, match=r"seq|t_ms|ball|unique|opponent"):
        RadioFrame(**{**base, **kwargs})  # type: ignore[arg-type]


def test_robot_entry_is_validated() -> None:
    with pytest.raises(ValueError, match="x_mm"):
        RobotEntry(1, Command.GOTO, 32768, 0, 0, 0, 0)
    with pytest.raises(ValueError, match="robot id"):
        RobotEntry(256, Command.GOTO, 0, 0, 0, 0, 0)


# --- frame_from_plan ----------------------------------------------------------------------------


def _world(ball: Ball | None = None) -> WorldState:
    return WorldState(
        ball=ball,
        home=(
            HomeRobot(2, 0.1234, -0.5676, 4.0, Role.CENTRE),
            HomeRobot(0, -1.25, 0.0, -math.pi, Role.GOALIE),
            HomeRobot(1, 50.0, -50.0, 0.7854, Role.DEFENDER),
        ),
        opponents=(Opponent(0.5, 0.3), Opponent(-40.0, 0.0)),
    )


def _plan() -> Plan:
    return Plan(
        mode=Mode.ATTACK,
        kicker=2,
        robots=(
            RobotPlan(2, Role.CENTRE, Command.KICK, 1.37, -0.2),
            RobotPlan(1, Role.DEFENDER, Command.GOTO, math.nan, 0.0),
            RobotPlan(9, Role.LEFT_WING, Command.GOTO, 0.0, 0.0),
        ),
    )


def test_frame_from_plan_rounds_clamps_and_wraps() -> None:
    frame = frame_from_plan(_plan(), _world(Ball(-40.0, 0.0015)), seq=65537, t_ms=2**32 + 7)
    assert (frame.seq, frame.t_ms, frame.halt_all) == (1, 7, False)
    # A seen ball far outside still never takes the unseen sentinel.
    assert frame.ball_mm == (-32767, 2)
    assert frame.opponents_mm == ((500, 300), (-32768, 0))
    by_id = {r.id: r for r in frame.robots}
    assert [r.id for r in frame.robots] == [0, 1, 2]  # robot 9 has no pose: left out
    assert by_id[2] == RobotEntry(
        2, Command.KICK, 123, -568, round((4.0 - 2 * math.pi) * 1000), 1370, -200
    )
    # No plan entry: halt in place; theta -pi stays -pi.
    assert by_id[0] == RobotEntry(0, Command.HALT, -1250, 0, -3142, -1250, 0)
    # A non-finite target: halt in place, with the pose clamped to i16.
    assert by_id[1] == RobotEntry(1, Command.HALT, 32767, -32768, 785, 32767, -32768)
    assert decode(encode(frame)) == frame


def test_ball_unseen_is_the_sentinel_on_the_wire() -> None:
    frame = frame_from_plan(_plan(), _world(None), seq=0, t_ms=0)
    assert frame.ball_mm is None
    assert encode_payload(frame)[8:12] == b"\x00\x80\x00\x80"


def test_halt_all_halts_everyone_in_place() -> None:
    for frame in (
        frame_from_plan(_plan(), _world(), seq=3, t_ms=4, halt_all=True),
        halt_frame(seq=3, t_ms=4, world=_world()),
        halted(frame_from_plan(_plan(), _world(), seq=9, t_ms=4), seq=3),
    ):
        assert frame.halt_all
        assert frame.seq == 3
        assert len(frame.robots) == 3
        for robot in frame.robots:
            assert robot.cmd is Command.HALT
            assert (robot.target_x_mm, robot.target_y_mm) == (robot.x_mm, robot.y_mm)
        wire = encode(frame)
        assert encode_payload(frame)[1] == 0x01
        assert decode(wire) == frame
    bare = halt_frame(seq=70000, t_ms=1)
    assert (bare.seq, bare.robots, bare.halt_all) == (70000 - 65536, (), True)

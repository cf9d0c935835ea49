"""Radio frame v1 (DESIGN.md §5, docs/radio.md): the values on the wire and their codec.

Encode and decode sit side by side so the layout lives in one place; firmware consumes
``RadioFrame`` values exactly as decoded from bytes, so the simulator's robots and real robots
see the same thing. Pure: stdlib only.
"""

from __future__ import annotations

import binascii
import math
import struct
from dataclasses import dataclass
from typing import Any

from server.radio.cobs import CobsError, cobs_decode, cobs_encode
from server.world import Command, Mode, Plan, WorldState

VERSION = 1
FLAG_HALT_ALL = 0x01
BALL_UNSEEN_MM = -32768
MAX_ENTRIES = 255  # n and m are u8
I16_MIN, I16_MAX = -32768, 32767

CMD_CODES: dict[Command, int] = {Command.HALT: 0, Command.GOTO: 1, Command.KICK: 2}
COMMANDS_BY_CODE: dict[int, Command] = {code: cmd for cmd, code in CMD_CODES.items()}

_HEADER = struct.Struct("<BBHIhhB")  # version, flags, seq, t_ms, ball x, ball y, n
_ROBOT = struct.Struct("<BBhhhhh")  # id, cmd, x, y, theta, target x, target y
_COUNT = struct.Struct("<B")
_OPPONENT = struct.Struct("<hh")
_CRC = struct.Struct(">H")  # the CRC goes high byte first, unlike every other field

MIN_PAYLOAD_BYTES = _HEADER.size + _COUNT.size
MAX_PAYLOAD_BYTES = MIN_PAYLOAD_BYTES + MAX_ENTRIES * (_ROBOT.size + _OPPONENT.size)
MAX_BODY_BYTES = MAX_PAYLOAD_BYTES + _CRC.size + (MAX_PAYLOAD_BYTES + _CRC.size) // 254 + 1
"""The longest COBS body a v1 frame can have; anything longer is garbage."""


class FrameError(ValueError):
    """Bytes that are not a valid v1 frame; the message names what is wrong."""


class CrcError(FrameError):
    """The CRC does not match: the frame was corrupted on the way."""


def _check_int(owner: str, value: object, low: int, high: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise ValueError(f"{owner} must be an integer in [{low}, {high}], got {value!r}")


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

    def __post_init__(self) -> None:
        _check_int("robot id", self.id, 0, 255)
        if not isinstance(self.cmd, Command):
            raise ValueError(f"robot {self.id}: cmd must be a Command, got {self.cmd!r}")
        for name in ("x_mm", "y_mm", "theta_mrad", "target_x_mm", "target_y_mm"):
            _check_int(f"robot {self.id} {name}", getattr(self, name), I16_MIN, I16_MAX)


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

    def __post_init__(self) -> None:
        _check_int("seq", self.seq, 0, 0xFFFF)
        _check_int("t_ms", self.t_ms, 0, 0xFFFFFFFF)
        _check_int("version", self.version, VERSION, VERSION)
        if not isinstance(self.halt_all, bool):
            raise ValueError(f"halt_all must be a bool, got {self.halt_all!r}")
        if self.ball_mm is not None:
            # -32768 is reserved for "not seen", so a seen ball never uses it.
            for axis, value in zip("xy", self.ball_mm, strict=True):
                _check_int(f"ball {axis}_mm", value, I16_MIN + 1, I16_MAX)
        if len(self.robots) > MAX_ENTRIES or len(self.opponents_mm) > MAX_ENTRIES:
            raise ValueError(f"a frame carries at most {MAX_ENTRIES} robots and opponents")
        ids = [robot.id for robot in self.robots]
        if len(set(ids)) != len(ids):
            raise ValueError(f"robot ids in a frame must be unique, got {ids}")
        for index, (x_mm, y_mm) in enumerate(self.opponents_mm):
            _check_int(f"opponent {index} x_mm", x_mm, I16_MIN, I16_MAX)
            _check_int(f"opponent {index} y_mm", y_mm, I16_MIN, I16_MAX)

    def entry(self, robot_id: int) -> RobotEntry | None:
        return next((robot for robot in self.robots if robot.id == robot_id), None)

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-ready values, in wire units (mm, mrad), cmd by name."""
        return {
            "version": self.version,
            "seq": self.seq,
            "t_ms": self.t_ms,
            "halt_all": self.halt_all,
            "ball_mm": None if self.ball_mm is None else list(self.ball_mm),
            "robots": [
                {
                    "id": r.id,
                    "cmd": r.cmd.value,
                    "x_mm": r.x_mm,
                    "y_mm": r.y_mm,
                    "theta_mrad": r.theta_mrad,
                    "target_x_mm": r.target_x_mm,
                    "target_y_mm": r.target_y_mm,
                }
                for r in self.robots
            ],
            "opponents_mm": [list(opponent) for opponent in self.opponents_mm],
        }


# --- encode and decode ------------------------------------------------------------------------


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, no final xor."""
    return binascii.crc_hqx(data, 0xFFFF)


def encode_payload(frame: RadioFrame) -> bytes:
    """The payload of §5 (before CRC and COBS)."""
    ball_x, ball_y = frame.ball_mm if frame.ball_mm is not None else (BALL_UNSEEN_MM,) * 2
    flags = FLAG_HALT_ALL if frame.halt_all else 0
    parts = [
        _HEADER.pack(frame.version, flags, frame.seq, frame.t_ms, ball_x, ball_y, len(frame.robots))
    ]
    parts.extend(
        _ROBOT.pack(
            r.id, CMD_CODES[r.cmd], r.x_mm, r.y_mm, r.theta_mrad, r.target_x_mm, r.target_y_mm
        )
        for r in frame.robots
    )
    parts.append(_COUNT.pack(len(frame.opponents_mm)))
    parts.extend(_OPPONENT.pack(x_mm, y_mm) for x_mm, y_mm in frame.opponents_mm)
    return b"".join(parts)


def encode(frame: RadioFrame) -> bytes:
    """The bytes on the wire: COBS(payload || crc16) || 0x00."""
    payload = encode_payload(frame)
    return cobs_encode(payload + _CRC.pack(crc16(payload))) + b"\x00"


def decode_payload(payload: bytes) -> RadioFrame:
    """Parse a payload whose CRC was already checked; raises FrameError naming the problem."""
    if len(payload) < MIN_PAYLOAD_BYTES:
        raise FrameError(f"payload too short: {len(payload)} bytes, need {MIN_PAYLOAD_BYTES}")
    version, flags, seq, t_ms, ball_x, ball_y, n = _HEADER.unpack_from(payload, 0)
    if version != VERSION:
        raise FrameError(f"unsupported frame version {version} (this decoder reads {VERSION})")
    if flags & ~FLAG_HALT_ALL:
        raise FrameError(f"reserved flag bits set: 0x{flags:02x}")
    offset = _HEADER.size
    m_offset = offset + n * _ROBOT.size
    if len(payload) < m_offset + _COUNT.size:
        raise FrameError(f"payload of {len(payload)} bytes is too short for {n} robots")
    (m,) = _COUNT.unpack_from(payload, m_offset)
    expected = m_offset + _COUNT.size + m * _OPPONENT.size
    if len(payload) != expected:
        raise FrameError(
            f"payload is {len(payload)} bytes but {n} robots and {m} opponents need {expected}"
        )
    if (ball_x == BALL_UNSEEN_MM) != (ball_y == BALL_UNSEEN_MM):
        raise FrameError(f"half a ball-unseen sentinel: ball ({ball_x}, {ball_y})")
    ball_mm = None if ball_x == BALL_UNSEEN_MM else (ball_x, ball_y)
    robots = []
    for robot_id, code, x_mm, y_mm, theta_mrad, tx_mm, ty_mm in _ROBOT.iter_unpack(
        payload[offset:m_offset]
    ):
        cmd = COMMANDS_BY_CODE.get(code)
        if cmd is None:
            raise FrameError(f"robot {robot_id}: unknown cmd {code}")
        robots.append(RobotEntry(robot_id, cmd, x_mm, y_mm, theta_mrad, tx_mm, ty_mm))
    opponents = tuple(_OPPONENT.iter_unpack(payload[m_offset + _COUNT.size :]))
    try:
        return RadioFrame(
            seq=seq,
            t_ms=t_ms,
            halt_all=bool(flags & FLAG_HALT_ALL),
            ball_mm=ball_mm,
            robots=tuple(robots),
            opponents_mm=opponents,
            version=version,
        )
    except ValueError as error:
        raise FrameError(str(error)) from None


def decode_body(body: bytes) -> RadioFrame:
    """Decode one COBS body (the bytes between two 0x00 delimiters); raises FrameError."""
    if len(body) > MAX_BODY_BYTES:
        raise FrameError(
            f"frame too long: {len(body)} bytes, a v1 frame is at most {MAX_BODY_BYTES}"
        )
    try:
        raw = cobs_decode(body)
    except CobsError as error:
        raise FrameError(str(error)) from None
    if len(raw) < MIN_PAYLOAD_BYTES + _CRC.size:
        raise FrameError(f"frame too short: {len(raw)} bytes after COBS")
    payload, (crc_sent,) = raw[: -_CRC.size], _CRC.unpack(raw[-_CRC.size :])
    crc_computed = crc16(payload)
    if crc_sent != crc_computed:
        raise CrcError(
            f"CRC mismatch: frame says 0x{crc_sent:04x}, payload gives 0x{crc_computed:04x}"
        )
    return decode_payload(payload)


def decode(data: bytes) -> RadioFrame:
    """Decode exactly one frame, with or without its trailing 0x00; raises FrameError."""
    return decode_body(data[:-1] if data.endswith(b"\x00") else data)


# --- from a plan ------------------------------------------------------------------------------


def _mm(value_m: float, low: int = I16_MIN) -> int:
    return min(max(round(value_m * 1000.0), low), I16_MAX)


def _mrad(theta_rad: float) -> int:
    wrapped = (theta_rad + math.pi) % (2.0 * math.pi) - math.pi
    return round(wrapped * 1000.0)


def frame_from_plan(
    plan: Plan, world: WorldState, *, seq: int, t_ms: int, halt_all: bool = False
) -> RadioFrame:
    """The frame for one plan: every home robot's pose from the world and its command.

    Metres become millimetres and radians milliradians, rounded and clamped to i16 (a seen ball
    never takes the -32768 sentinel). A home robot without a plan entry, a plan target that is
    not finite, and every robot under ``halt_all`` get ``halt`` with the target where it stands;
    plan entries for robots the world does not hold are left out (their pose is unknown).
    ``seq`` and ``t_ms`` wrap to their field widths.
    """
    robots = []
    for robot in sorted(world.home, key=lambda r: r.id)[:MAX_ENTRIES]:
        x_mm, y_mm = _mm(robot.x_m), _mm(robot.y_m)
        planned = plan.for_robot(robot.id)
        cmd, tx_mm, ty_mm = Command.HALT, x_mm, y_mm
        if (
            planned is not None
            and not halt_all
            and math.isfinite(planned.target_x_m)
            and math.isfinite(planned.target_y_m)
        ):
            cmd = Command(planned.command)
            tx_mm, ty_mm = _mm(planned.target_x_m), _mm(planned.target_y_m)
            if cmd is Command.HALT:
                tx_mm, ty_mm = x_mm, y_mm
        robots.append(RobotEntry(robot.id, cmd, x_mm, y_mm, _mrad(robot.theta_rad), tx_mm, ty_mm))
    ball = world.ball
    return RadioFrame(
        seq=seq % 0x10000,
        t_ms=t_ms % 0x100000000,
        halt_all=halt_all,
        ball_mm=None if ball is None else (_mm(ball.x_m, I16_MIN + 1), _mm(ball.y_m, I16_MIN + 1)),
        robots=tuple(robots),
        opponents_mm=tuple((_mm(o.x_m), _mm(o.y_m)) for o in world.opponents[:MAX_ENTRIES]),
    )


def halt_frame(*, seq: int, t_ms: int, world: WorldState | None = None) -> RadioFrame:
    """A HALT_ALL frame: every robot of ``world`` (if given) told ``halt`` where it stands."""
    if world is None:
        return RadioFrame(seq % 0x10000, t_ms % 0x100000000, True, None, (), ())
    return frame_from_plan(
        Plan(mode=Mode.DEFEND, kicker=None, robots=()), world, seq=seq, t_ms=t_ms, halt_all=True
    )


def halted(frame: RadioFrame, *, seq: int) -> RadioFrame:
    """The same poses as ``frame`` with HALT_ALL set and every robot told ``halt`` in place."""
    robots = tuple(
        RobotEntry(r.id, Command.HALT, r.x_mm, r.y_mm, r.theta_mrad, r.x_mm, r.y_mm)
        for r in frame.robots
    )
    return RadioFrame(
        seq % 0x10000, frame.t_ms, True, frame.ball_mm, robots, frame.opponents_mm, frame.version
    )

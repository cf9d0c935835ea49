"""A second v1 decoder written from DESIGN.md §5 alone, sharing no code with server.radio.

It decodes the way a firmware author would in C: a byte-at-a-time COBS loop, a bitwise CRC and
hand-assembled little-endian integers. If the console's bytes pass here, they follow the spec,
not just the console's own reading of it. Returns plain dicts.
"""

from __future__ import annotations

from typing import Any


def crc16_ccitt_false(data: bytes) -> int:
    crc = 0xFFFF
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
            crc &= 0xFFFF
    return crc


def unstuff(body: bytes) -> bytes | None:
    out = []
    i = 0
    while i < len(body):
        code = body[i]
        if code == 0 or i + code > len(body):
            return None
        for j in range(1, code):
            if body[i + j] == 0:
                return None
            out.append(body[i + j])
        i += code
        if code < 0xFF and i < len(body):
            out.append(0)
    return bytes(out)


def _u(data: bytes, at: int, size: int) -> int:
    value = 0
    for k in range(size):
        value |= data[at + k] << (8 * k)
    return value


def _s16(data: bytes, at: int) -> int:
    value = _u(data, at, 2)
    return value - 0x10000 if value >= 0x8000 else value


def decode_wire_frame(wire: bytes) -> dict[str, Any] | None:
    """One frame with its trailing 0x00; None unless it is a valid v1 frame."""
    if len(wire) < 2 or wire[-1] != 0 or 0 in wire[:-1]:
        return None
    raw = unstuff(wire[:-1])
    if raw is None or len(raw) < 16:
        return None
    payload, crc_hi, crc_lo = raw[:-2], raw[-2], raw[-1]
    if crc16_ccitt_false(payload) != (crc_hi << 8 | crc_lo):
        return None
    if payload[0] != 1:
        return None
    n = payload[12]
    at = 13
    robots = []
    for _ in range(n):
        if at + 12 > len(payload):
            return None
        robots.append(
            {
                "id": payload[at],
                "cmd": payload[at + 1],
                "x_mm": _s16(payload, at + 2),
                "y_mm": _s16(payload, at + 4),
                "theta_mrad": _s16(payload, at + 6),
                "target_x_mm": _s16(payload, at + 8),
                "target_y_mm": _s16(payload, at + 10),
            }
        )
        at += 12
    if at >= len(payload):
        return None
    m = payload[at]
    at += 1
    opponents = []
    for _ in range(m):
        if at + 4 > len(payload):
            return None
        opponents.append((_s16(payload, at), _s16(payload, at + 2)))
        at += 4
    if at != len(payload):
        return None
    ball_x, ball_y = _s16(payload, 8), _s16(payload, 10)
    return {
        "version": payload[0],
        "halt_all": bool(payload[1] & 1),
        "flags": payload[1],
        "seq": _u(payload, 2, 2),
        "t_ms": _u(payload, 4, 4),
        "ball": None if (ball_x, ball_y) == (-32768, -32768) else (ball_x, ball_y),
        "robots": robots,
        "opponents": opponents,
    }

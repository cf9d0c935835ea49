"""Datagrams to league messages, with every bad one counted and dropped, never raised.

A datagram is dropped when it is not protobuf at all (random bytes, a cut packet), when it parses
but lacks a required field (protobuf parses those; ``IsInitialized`` tells), or when it carries
nothing we can use (a wrapper with neither detection nor geometry: what a field of the wrong wire
type leaves, since protobuf keeps such a field as unknown).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import TypeVar

from google.protobuf.message import DecodeError, Message

from server.league.proto.ssl_gc_referee_message_pb2 import Referee
from server.league.proto.ssl_vision_wrapper_pb2 import SSL_WrapperPacket

M = TypeVar("M", bound=Message)


class PacketError(ValueError):
    """A datagram that is not a usable league message; ``reason`` is its counter's key."""

    def __init__(self, reason: str, message: str) -> None:
        super().__init__(message)
        self.reason = reason


def parse(kind: type[M], data: bytes) -> M:
    """One message of ``kind`` from ``data``; PacketError naming the problem."""
    message = kind()
    try:
        message.ParseFromString(data)
    except DecodeError:
        raise PacketError("corrupt", f"{kind.__name__}: not a protobuf message") from None
    if not message.IsInitialized():
        errors: list[str] = getattr(message, "FindInitializationErrors", list)()
        missing = ", ".join(errors[:3]) or "fields"
        raise PacketError("missing_fields", f"{kind.__name__}: missing required {missing}")
    return message


def parse_wrapper(data: bytes) -> SSL_WrapperPacket:
    packet = parse(SSL_WrapperPacket, data)
    if not packet.HasField("detection") and not packet.HasField("geometry"):
        raise PacketError("empty", "SSL_WrapperPacket: neither detection nor geometry")
    return packet


def parse_referee(data: bytes) -> Referee:
    return parse(Referee, data)


@dataclass
class PacketCounts:
    """What a receiver made of its datagrams: for health, the stats and the tests."""

    received: int = 0
    decoded: int = 0
    dropped: Counter[str] = field(default_factory=Counter)
    last_error: str | None = None

    def ok(self) -> None:
        self.received += 1
        self.decoded += 1

    def bad(self, error: PacketError) -> None:
        self.received += 1
        self.dropped[error.reason] += 1
        self.last_error = str(error)

    @property
    def dropped_total(self) -> int:
        return sum(self.dropped.values())

    def as_dict(self) -> dict[str, object]:
        return {
            "received": self.received,
            "decoded": self.decoded,
            "dropped": dict(self.dropped),
            "last_error": self.last_error,
        }

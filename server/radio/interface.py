"""What the console loop needs from a radio link, so it cannot tell the simulator from hardware.

``SerialLink`` (a real port) and ``PipeLink`` (in process, to the simulator's firmware) both fit.
"""

from __future__ import annotations

from typing import Protocol

from server.radio.stats import RadioStats
from server.world import Plan, WorldState


class RadioLink(Protocol):
    def send(self, plan: Plan, world: WorldState) -> None:
        """Offer the newest plan; it replaces any plan not yet on the wire. Never blocks."""
        ...

    def halt(self) -> None:
        """Send HALT_ALL now (ahead of any pending plan); nothing more until the next ``send``."""
        ...

    def stats(self) -> RadioStats: ...

    def written(self) -> bytes:
        """The bytes that went on the air since the last call, when the link can show them
        (the simulator's pipe); b"" when it cannot (a serial port). Never blocks."""
        ...

    def close(self) -> None:
        """Send HALT_ALL, then release the port."""
        ...

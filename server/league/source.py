"""League vision (and the referee) as the console's frame source: ``--source ssl:[GROUP:]PORT``
with ``--referee [GROUP:]PORT``.

Each ``read`` takes every datagram waiting on both sockets; ``see`` merges and tracks what came
(``LeagueVision``) into the tick's vision result. The referee's newest message sets the sides,
our goalkeeper and the gate (``referee.Gate``) that the loop applies to the plan: HALT stops the
robots at once, STOP keeps them clear of the ball. Every change of the referee's state is an
event for the recording. Without ``--referee`` the team plays (the gate stays ``play``).
"""

from __future__ import annotations

import time

from server.league.net import Endpoint, UdpReceiver
from server.league.referee import Gate, RefereeState, changes, referee_state, restrain
from server.league.view import TeamColour
from server.league.vision import LeagueVision
from server.league.wire import PacketCounts, PacketError, parse_referee
from server.vision.identify import Detections
from server.vision.pipeline import VisionResult
from server.vision.sources import CapturedFrame
from server.vision.tracking import FrameStatus, Tracker
from server.world import Plan, WorldState


class LeagueSource:
    paced = True
    """The loop ticks at its own rate; each tick drains the sockets (latest wins)."""

    def __init__(
        self,
        vision: Endpoint,
        colour: TeamColour,
        *,
        referee: Endpoint | None = None,
        interface: str = "0.0.0.0",
    ) -> None:
        self.name = f"ssl {vision}"
        self.colour = colour
        self.vision = LeagueVision(colour)
        self.referee_counts = PacketCounts()
        self.referee: RefereeState | None = None
        self._events: list[tuple[str, str]] = []
        self._seq = 0
        self._vision_rx = UdpReceiver(vision, interface=interface)
        self._referee_rx: UdpReceiver | None = None
        if referee is not None:
            try:
                self._referee_rx = UdpReceiver(referee, interface=interface)
            except BaseException:
                self._vision_rx.close()
                raise

    @property
    def gate(self) -> Gate:
        return Gate.PLAY if self.referee is None else self.referee.gate

    @property
    def halted(self) -> bool:
        return self.gate is Gate.HALT

    @property
    def tracker(self) -> Tracker:
        return self.vision.tracker

    def read(self) -> CapturedFrame:
        """Take what has come; a frame with no image (league vision sends no pictures)."""
        for t_ns, data in self._vision_rx.read():
            self.vision.feed(data, t_ns)
        if self._referee_rx is not None:
            for _, data in self._referee_rx.read():
                self._referee(data)
        self._seq += 1
        return CapturedFrame(self._seq, time.monotonic_ns(), None, None, self.name)

    def _referee(self, data: bytes) -> None:
        try:
            state = referee_state(parse_referee(data), self.colour)
        except PacketError as error:
            self.referee_counts.bad(error)
            return
        self.referee_counts.ok()
        self._events.extend(changes(self.referee, state))
        self.referee = state
        if self.vision.set_side(state.blue_on_positive_half):
            self._events.append(("referee", "our half changed: tracks restarted"))
        self.vision.set_goalie(state.our_goalie)

    def see(self) -> VisionResult:
        """The tracked world after this tick's packets (COASTED when none came)."""
        start = time.perf_counter_ns()
        status = self.vision.step()
        tracker = self.vision.tracker
        world = self.vision.world()
        error = None if status is not None else "no vision packet this tick"
        return VisionResult(
            world,
            Detections(),
            world.t_ns,
            FrameStatus.COASTED if status is None else status,
            error,
            (time.perf_counter_ns() - start) / 1e3,
            tracker.home_ages_ns(),
        )

    def restrain(self, plan: Plan, world: WorldState) -> Plan:
        return restrain(plan, world, self.gate)

    def take_events(self) -> list[tuple[str, str]]:
        events, self._events = self._events, []
        return events

    def health(self) -> dict[str, object]:
        return {
            "vision": self.vision.counts.as_dict(),
            "referee": self.referee_counts.as_dict(),
            "gate": self.gate.value,
            "command": None if self.referee is None else self.referee.command,
            "stage": None if self.referee is None else self.referee.stage,
            "field_from_geometry": self.vision.geometry_seen,
        }

    def close(self) -> None:
        self._vision_rx.close()
        if self._referee_rx is not None:
            self._referee_rx.close()

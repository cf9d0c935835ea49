"""League vision as a world: datagrams in, a tracked ``WorldState`` out (pure: no sockets).

Each datagram is decoded (bad ones counted and dropped), its camera frame placed on our clock,
and held by the camera merger; ``step`` merges what came since the last step and advances our
tracker (server/vision/tracking.py) with it. The geometry packet gives the field spec, robot ids
come from the packets, and roles from ``roles.assign_roles`` (the referee's goalkeeper is the
goalie once the referee has said).
"""

from __future__ import annotations

from dataclasses import dataclass

from server.field import FieldSpec
from server.league.decode import LEAGUE_GRID_NX, CameraFrame, camera_frame, field_spec
from server.league.merge import CameraMerger, detections
from server.league.proto.ssl_vision_wrapper_pb2 import SSL_WrapperPacket
from server.league.roles import assign_roles
from server.league.view import LeagueView, TeamColour
from server.league.wire import PacketCounts, PacketError, parse_wrapper
from server.vision.tracking import FrameStatus, Tracker, TrackerParams
from server.world import WorldState

RESYNC_NS = 1_000_000_000
"""A sender clock that drifts this far from ours is re-anchored (a restarted vision)."""
LEAGUE_TRACKER = TrackerParams(max_robot_speed_mps=6.0, max_opponent_tracks=16)
"""League robots run faster than the '98 robots, and a side may field 11 of them."""


@dataclass
class SenderClock:
    """Maps the sender's capture times onto our monotonic clock, keeping their spacing.

    Anchored on the first frame (offset = our receive time - its capture time), so frames
    from different cameras keep their true order and intervals."""

    offset_ns: int | None = None

    def local_ns(self, sender_ns: int, now_ns: int) -> int:
        if self.offset_ns is None or abs(sender_ns + self.offset_ns - now_ns) > RESYNC_NS:
            self.offset_ns = now_ns - sender_ns
        return sender_ns + self.offset_ns


class LeagueVision:
    """One team's view of a league vision stream."""

    def __init__(
        self,
        colour: TeamColour,
        *,
        field: FieldSpec | None = None,
        grid_nx: int = LEAGUE_GRID_NX,
        tracker: TrackerParams = LEAGUE_TRACKER,
    ) -> None:
        self.view = LeagueView(colour)
        self.grid_nx = grid_nx
        self.counts = PacketCounts()
        self.clock = SenderClock()
        self.merger = CameraMerger()
        self.tracker = Tracker(field=field or FieldSpec(), params=tracker)
        self.geometry_seen = field is not None
        self.goalie_id: int | None = None
        self.last_frame: CameraFrame | None = None
        self._ids: frozenset[int] = frozenset()

    @property
    def field(self) -> FieldSpec:
        return self.tracker.field

    def feed(self, data: bytes, now_ns: int) -> SSL_WrapperPacket | None:
        """One datagram received at ``now_ns``; the packet, or None when it was dropped."""
        try:
            packet = parse_wrapper(data)
            if packet.HasField("geometry"):
                self._geometry(packet)
            if packet.HasField("detection"):
                frame = camera_frame(packet.detection)
                self.merger.add(frame, self.clock.local_ns(frame.t_capture_ns, now_ns))
                self.last_frame = frame
        except PacketError as error:
            self.counts.bad(error)
            return None
        self.counts.ok()
        return packet

    def _geometry(self, packet: SSL_WrapperPacket) -> None:
        try:
            spec = field_spec(packet.geometry, self.grid_nx)
        except ValueError as error:
            raise PacketError("bad_geometry", str(error)) from None
        self.geometry_seen = True
        if spec != self.tracker.field:
            self.tracker.field = spec

    def set_side(self, blue_on_positive_half: bool | None) -> bool:
        """The referee's word on the sides; True when it turned our frame (tracks restart)."""
        view = LeagueView.for_side(self.view.colour, blue_on_positive_half)
        if view == self.view:
            return False
        self.view = view
        self.tracker.reset()
        return True

    def set_goalie(self, robot_id: int | None) -> None:
        if robot_id != self.goalie_id:
            self.goalie_id = robot_id
            self._ids = frozenset()  # roles are assigned again on the next step

    def step(self) -> FrameStatus | None:
        """Track what came since the last step (None: nothing came)."""
        merged = self.merger.take()
        if merged is None:
            return None
        status = self.tracker.update(merged.t_ns, detections(merged, self.view))
        ids = frozenset(self.tracker.home_ages_ns())
        if ids != self._ids:
            self._ids = ids
            self.tracker.set_roles(assign_roles(ids, self.goalie_id))
        return status

    def world(self) -> WorldState:
        return self.tracker.world()

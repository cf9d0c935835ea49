"""Our own vision out as league vision (``--ssl-out [GROUP:]PORT``): one SSL_WrapperPacket per
tick with source OTHER, real capture and send times (unix seconds), and rising frame numbers,
plus the geometry once a second, so league tools (ssl-vision-client, autorefs, other teams'
software) can read what the console sees."""

from __future__ import annotations

import time
from collections.abc import Callable

from server.league.encode import detection_packet, geometry_packet
from server.league.net import Endpoint, UdpSender
from server.league.view import LeagueView
from server.world import WorldState

GEOMETRY_EVERY_NS = 1_000_000_000


class SslOut:
    def __init__(
        self,
        endpoint: Endpoint,
        view: LeagueView | Callable[[], LeagueView],
        *,
        interface: str = "0.0.0.0",
        camera_id: int = 0,
    ) -> None:
        # The view may follow the referee (league vision in, our vision out): asked each time.
        self._view = view if callable(view) else (lambda: view)
        self.camera_id = camera_id
        self._udp = UdpSender(endpoint, interface=interface)
        self.frames = 0
        self._geometry_ns: int | None = None
        # Our clock is monotonic; league packets carry unix time.
        self._unix_minus_mono_ns = time.time_ns() - time.monotonic_ns()

    def send(self, world: WorldState, t_capture_ns: int) -> None:
        """``world`` as seen at monotonic time ``t_capture_ns``."""
        now_ns = time.monotonic_ns()
        if self._geometry_ns is None or now_ns - self._geometry_ns >= GEOMETRY_EVERY_NS:
            self._udp.send(geometry_packet(world.field))
            self._geometry_ns = now_ns
        packet = detection_packet(
            world,
            self._view(),
            frame_number=self.frames,
            t_capture_s=(t_capture_ns + self._unix_minus_mono_ns) / 1e9,
            t_sent_s=(time.monotonic_ns() + self._unix_minus_mono_ns) / 1e9,
            camera_id=self.camera_id,
        )
        self._udp.send(packet)
        self.frames += 1

    @property
    def errors(self) -> int:
        return self._udp.errors

    def close(self) -> None:
        self._udp.close()

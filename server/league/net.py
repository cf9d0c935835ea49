"""The league's UDP endpoints: the only module of the league package that touches sockets.

League software multicasts (vision on 224.5.23.2:10006, the referee on 224.5.23.1:10003); a
receiver joins the group on the interface it is given and takes every waiting datagram without
blocking. An address that is not multicast is bound as plain unicast UDP (``127.0.0.1:PORT``),
which is also how tests run where the loopback has no multicast route.
"""

from __future__ import annotations

import ipaddress
import socket
import struct
import time
from collections.abc import Callable
from dataclasses import dataclass

from server.errors import UserError
from server.league.simcmd import robot_control, stop_all, teleport
from server.league.view import LeagueView
from server.radio.stats import RadioStats, StatsRecorder
from server.world import Plan, WorldState

VISION_GROUP, VISION_PORT = "224.5.23.2", 10006
REFEREE_GROUP, REFEREE_PORT = "224.5.23.1", 10003
MAX_DATAGRAM = 65536
MAX_PER_READ = 1024
"""Datagrams taken per ``read``: the rest wait for the next tick (the loop never stalls)."""


@dataclass(frozen=True, slots=True)
class Endpoint:
    host: str
    port: int

    @property
    def multicast(self) -> bool:
        return ipaddress.ip_address(self.host).is_multicast

    def __str__(self) -> str:
        return f"{self.host}:{self.port}"


def parse_endpoint(text: str, default_host: str, flag: str) -> Endpoint:
    """``[HOST:]PORT`` (HOST an IPv4 address); UserError naming the flag."""
    host, sep, port = text.rpartition(":")
    host = host if sep else default_host
    try:
        ipaddress.IPv4Address(host)
        number = int(port)
    except ValueError:
        raise UserError(
            f"{flag} {text!r}: expected [GROUP:]PORT, like {default_host}:10006"
        ) from None
    if not 0 < number < 65536:
        raise UserError(f"{flag} {text!r}: the port must be in 1..65535")
    return Endpoint(host, number)


class UdpReceiver:
    """Datagrams to one endpoint, multicast (joined on ``interface``) or unicast."""

    def __init__(self, endpoint: Endpoint, *, interface: str = "0.0.0.0") -> None:
        self.endpoint = endpoint
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        try:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            if endpoint.multicast:
                sock.bind(("", endpoint.port))
                membership = struct.pack(
                    "4s4s", socket.inet_aton(endpoint.host), socket.inet_aton(interface)
                )
                sock.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, membership)
            else:
                sock.bind((endpoint.host, endpoint.port))
            sock.setblocking(False)
        except OSError as error:
            sock.close()
            raise UserError(f"{endpoint}: cannot listen ({error.strerror or error})") from None
        self._sock = sock

    @property
    def port(self) -> int:
        """The bound port (the one asked for, or the one the system chose for port 0)."""
        return int(self._sock.getsockname()[1])

    def read(self) -> list[tuple[int, bytes]]:
        """Every datagram waiting (up to MAX_PER_READ), each with its receive time."""
        out = []
        for _ in range(MAX_PER_READ):
            try:
                data = self._sock.recv(MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                break
            out.append((time.monotonic_ns(), data))
        return out

    def close(self) -> None:
        self._sock.close()


class UdpSender:
    """Datagrams to one endpoint; multicast goes out on ``interface`` (TTL 1: the local net)."""

    def __init__(self, endpoint: Endpoint, *, interface: str = "0.0.0.0") -> None:
        self.endpoint = endpoint
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        if endpoint.multicast:
            self._sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)
            self._sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
            self._sock.setsockopt(
                socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton(interface)
            )
        self.sent = 0
        self.errors = 0
        self.last_error: str | None = None

    def send(self, data: bytes) -> bool:
        try:
            self._sock.sendto(data, (self.endpoint.host, self.endpoint.port))
        except OSError as error:  # a network hiccup must not end the loop
            self.errors += 1
            self.last_error = f"{self.endpoint}: {error.strerror or error}"
            return False
        self.sent += 1
        return True

    def close(self) -> None:
        self._sock.close()


SIM_CONTROL_PORT = 10300
"""The simulation control port of grSim and the ER-Force simulator (the protocol's default)."""


class SimRobotLink:
    """A radio link (server/radio/interface.py) to a league simulator's robot control port:
    each plan goes out at once as one RobotControl datagram; HALT sends every robot zero
    velocity. ``place`` teleports through the simulator's control port (a match reset)."""

    def __init__(
        self,
        endpoint: Endpoint,
        view: LeagueView | Callable[[], LeagueView],
        control: Endpoint | None = None,
    ) -> None:
        # The view may follow the referee (which half is ours): then it is asked each time.
        self._view = view if callable(view) else (lambda: view)
        self._udp = UdpSender(endpoint)
        self._control = UdpSender(control or Endpoint(endpoint.host, SIM_CONTROL_PORT))
        self._stats = StatsRecorder(f"sslsim:{endpoint}")
        self._stats.link_up(reconnect=False)
        self._ids: set[int] = set()

    def send(self, plan: Plan, world: WorldState) -> None:
        self._ids.update(r.id for r in plan.robots)
        try:
            data = robot_control(plan, world, self._view())
        except ValueError as error:
            self._stats.bad_plan(str(error))
            return
        self._write(data, halt=False)

    def halt(self) -> None:
        self._write(stop_all(self._ids), halt=True)

    def place(
        self, robots: list[tuple[int, float, float, float]], ball: tuple[float, float] | None
    ) -> bool:
        """Teleport our robots (id, x_m, y_m, theta_rad; our frame) and the ball, at rest."""
        return self._control.send(teleport(self._view(), robots, ball))

    def _write(self, data: bytes, *, halt: bool) -> None:
        if self._udp.send(data):
            self._stats.sent(len(data), halt=halt)
        else:
            self._stats.write_error(self._udp.last_error or "send failed")

    def stats(self) -> RadioStats:
        return self._stats.snapshot()

    def written(self) -> bytes:
        """Nothing to show: the datagrams are not radio frames (the recorder keeps the plan)."""
        return b""

    def close(self) -> None:
        self.halt()
        self._udp.close()
        self._control.close()

"""End to end: ``maps-console serve --source ssl:...`` in a subprocess fed by a league-format
sender in the test over multicast on the loopback interface; the robots appear in /api/state
with the packets' ids at the right place in our frame, MAPS' commands reach a league simulator's
port, and the referee's HALT stops them."""

from __future__ import annotations

import math
import socket
import threading
import time
from collections.abc import Callable

import httpx
import pytest

from server.cli import main
from server.league.net import Endpoint, UdpReceiver, UdpSender
from server.league.proto.ssl_simulation_robot_control_pb2 import RobotControl
from tests.console.servers import TOKEN, ServeProcess
from tests.league import packets

LOOPBACK = "127.0.0.1"
VISION_GROUP, REFEREE_GROUP = "224.5.23.2", "224.5.23.1"


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind((LOOPBACK, 0))
        return int(s.getsockname()[1])


class Sender:
    """Two cameras at 60 Hz: blue robots 1 and 4, yellow 0, the ball; robot 4 in the overlap."""

    def __init__(self, vision: Endpoint, referee: Endpoint) -> None:
        self.vision = UdpSender(vision, interface=LOOPBACK)
        self.referee = UdpSender(referee, interface=LOOPBACK)
        self.command = "FORCE_START"
        self.counter = 1
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        frame = 0
        while not self._stop.is_set() and frame < 60 * 60:
            t = time.time()
            if frame % 60 == 0:
                self.vision.send(packets.geometry(9000, 6000, 1000, 180))
            self.vision.send(
                packets.detection(
                    camera=0,
                    frame=frame,
                    t_capture=t,
                    balls=[(1000.0, 500.0)],
                    blue=[(1, -3500.0, 200.0, 0.0), (4, 20.0, -300.0, 0.5)],
                    yellow=[(0, 2000.0, 0.0, 3.1)],
                )
            )
            self.vision.send(
                packets.detection(
                    camera=1,
                    frame=frame,
                    t_capture=t + 0.001,
                    blue=[(4, 28.0, -306.0, 0.52)],
                    yellow=[(0, 2004.0, 2.0, 3.1)],
                )
            )
            if frame % 6 == 0:
                self.referee.send(
                    packets.referee(self.command, counter=self.counter, blue_on_positive=False)
                )
            frame += 1
            self._stop.wait(1 / 60)

    def __enter__(self) -> Sender:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(2)
        self.vision.close()
        self.referee.close()


def _until(check: Callable[[], object], timeout_s: float = 30.0) -> object:
    deadline = time.monotonic() + timeout_s
    while True:
        value = check()
        if value:
            return value
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


def _commands(receiver: UdpReceiver) -> list[dict[int, tuple[float, float, float]]]:
    out = []
    for _, data in receiver.read():
        control = RobotControl()
        control.ParseFromString(data)
        out.append(
            {
                c.id: (
                    c.move_command.global_velocity.vel_x,
                    c.move_command.global_velocity.vel_y,
                    c.kick_speed,
                )
                for c in control.robot_commands
            }
        )
    return out


def test_serve_plays_on_league_vision_and_obeys_the_referee() -> None:
    vision = Endpoint(VISION_GROUP, _free_port())
    referee = Endpoint(REFEREE_GROUP, _free_port())
    simulator = UdpReceiver(Endpoint(LOOPBACK, 0))
    args = (
        "--source", f"ssl:{vision}", "--ssl-interface", LOOPBACK, "--team", "blue",
        "--referee", str(referee), "--radio", f"sslsim:{LOOPBACK}:{simulator.port}",
        "--no-record", "--viser-port", "-1", "--token", TOKEN,
    )  # fmt: skip
    try:
        with (
            Sender(vision, referee) as sender,
            ServeProcess(*args) as serve,
            httpx.Client(base_url=serve.base_url, timeout=5.0) as client,
        ):

            def state() -> dict | None:
                response = client.get("/api/state")
                return response.json() if response.status_code == 200 else None

            def robots_seen() -> dict | None:
                s = state()
                if not s or len(s["world"]["home"]) != 2 or not s["sent"]:
                    return None
                # The geometry packet comes once a second: wait for it, not just the robots.
                return s if s["world"]["field"]["length_m"] == 9.0 else None

            seen = _until(robots_seen)
            world = seen["world"]
            assert world["field"]["length_m"] == 9.0
            home = {r["id"]: r for r in world["home"]}
            assert sorted(home) == [1, 4]  # ids from the packets; 4 seen twice is one robot
            assert (home[1]["x"], home[1]["y"]) == pytest.approx((-3.5, 0.2), abs=0.01)
            assert (home[4]["x"], home[4]["y"]) == pytest.approx((0.024, -0.303), abs=0.01)
            assert (world["ball"]["x"], world["ball"]["y"]) == pytest.approx((1.0, 0.5), abs=0.01)
            assert [(o["x"], o["y"]) for o in world["opponents"]] == [
                pytest.approx((2.002, 0.001), abs=0.01)
            ]
            assert any(c for c in _commands(simulator))  # MAPS drives the simulated robots
            _until(lambda: any(any(v[:2]) for c in _commands(simulator) for v in c.values()))
            sender.command, sender.counter = "HALT", 2
            _until(lambda: (s := state()) and not s["sent"])
            _commands(simulator)  # what was on the way
            time.sleep(0.3)
            after = _commands(simulator)
            assert after and all(v == (0.0, 0.0, 0.0) for c in after for v in c.values())
            events = [e["detail"] for e in state()["events"] if e["kind"] == "referee"]
            assert "HALT: halt (NORMAL_FIRST_HALF)" in events
            sender.command, sender.counter = "STOP", 3  # the robots move again, nobody kicks
            _until(lambda: (s := state()) and s["sent"])
            time.sleep(0.3)
            stopped = _commands(simulator)
            assert stopped and all(v[2] == 0.0 for c in stopped for v in c.values())
            plan = state()["plan"]
            ball = (world["ball"]["x"], world["ball"]["y"])
            for robot in plan["robots"]:
                assert robot["command"] == "goto"
                target = (robot["target"]["x"], robot["target"]["y"])
                assert math.dist(target, ball) >= 0.5
    finally:
        simulator.close()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--source", "ssl:nowhere"], "source"),
        (["--source", "ssl", "--radio", "sslsim:10301"], "sslsim:HOST:PORT"),
        (["--source", "sim", "--referee", "10003"], "--referee drives the team"),
        (["--source", "sim", "--radio", "sslsim:127.0.0.1:10301"], "needs --source ssl"),
        (["--source", "ssl", "--ssl-interface", "eth0"], "IPv4 address"),
        (["--ssl-out", "224.5.23.2:99999"], "ssl_out"),
    ],
)
def test_bad_league_flags_are_one_line_and_exit_2(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    code = main(["serve", "--port", "0", "--no-record", "--viser-port", "-1", *argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and message in err[0], err

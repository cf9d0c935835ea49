"""A real ``maps-console serve`` process on an ephemeral port: stream rate, Origin check,
clients that never read, and what a killed process leaves in its recording."""

from __future__ import annotations

import base64
import json
import os
import signal
import socket
import struct
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from mcap.stream_reader import StreamReader
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from server.console.wire import decode_frame
from tests.console.servers import ServeProcess

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def served(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[ServeProcess, Path]]:
    folder = tmp_path_factory.mktemp("served")
    with ServeProcess("--record", str(folder)) as server:
        yield server, folder


def _watch(port: int, seconds: float) -> tuple[float, list[dict[str, object]]]:
    """Frames per second a reading client gets, and the frames' JSON parts."""
    bodies = []
    with connect(f"ws://127.0.0.1:{port}/ws/live", open_timeout=10) as ws:
        hello = ws.recv(timeout=10)
        assert isinstance(hello, str) and '"type":"hello"' in hello
        ws.recv(timeout=10)  # the first frame: start counting from here
        start = time.monotonic()
        while (elapsed := time.monotonic() - start) < seconds:
            message = ws.recv(timeout=5)
            if isinstance(message, bytes):
                bodies.append(decode_frame(message)[0])
    return len(bodies) / elapsed, bodies


def _tick_share(bodies: list[dict[str, object]]) -> float:
    """The fraction of the loop's ticks over the watch that reached the client."""
    seqs = [int(str(b["seq"])) for b in bodies]
    return len(seqs) / (seqs[-1] - seqs[0] + 1)


def _silent_client(port: int) -> socket.socket:
    """A WebSocket client that completes the handshake and then never reads a byte."""
    sock = socket.socket()
    # Before connecting, so the window it offers stays tiny and the server's sends back up.
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.settimeout(5)
    sock.connect(("127.0.0.1", port))
    key = base64.b64encode(os.urandom(16)).decode()
    sock.sendall(
        (
            f"GET /ws/live HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
            f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
        ).encode()
    )
    response = b""
    while b"\r\n\r\n" not in response:
        response += sock.recv(1)
    assert response.startswith(b"HTTP/1.1 101")
    fields = ["kick_to", "action_selection", *[f"attack_goto/{i}" for i in range(1, 5)]]
    fields += ["defend_goto/1", "defend_goto/2"]  # 8 grids: about 4 KB more a frame
    payload = json.dumps({"type": "subscribe", "fields": fields}).encode()
    mask = os.urandom(4)
    masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
    sock.sendall(bytes([0x81, 0x80 | 126]) + struct.pack(">H", len(payload)) + mask + masked)
    return sock


def test_the_stream_delivers_30_frames_a_second_of_a_match_in_play(
    served: tuple[ServeProcess, Path],
) -> None:
    server, _ = served
    rate, bodies = _watch(server.port, 3.0)
    assert rate >= 30.0, f"{rate:.1f} frames/s"
    plans = {str(b["plan"]["robots"]) for b in bodies if b.get("plan")}  # type: ignore[index]
    assert len(plans) >= 10  # the plan changes as the match plays (targets are cell centres)
    seqs = [b["seq"] for b in bodies]
    assert seqs == sorted(seqs)
    worlds = {str(b["world"]["home"]) for b in bodies}  # type: ignore[index]
    assert len(worlds) > len(bodies) / 2  # robots move


@pytest.mark.faults
def test_a_foreign_origin_is_refused(served: tuple[ServeProcess, Path]) -> None:
    server, _ = served
    for origin in ("http://evil.example", f"http://evil.example:{server.port}", "null"):
        with pytest.raises(InvalidStatus) as refused:
            connect(f"ws://127.0.0.1:{server.port}/ws/live", origin=origin, open_timeout=5)  # type: ignore[arg-type]
        assert refused.value.response.status_code == 403
    own = f"http://127.0.0.1:{server.port}"
    with connect(f"ws://127.0.0.1:{server.port}/ws/live", origin=own, open_timeout=5) as ws:  # type: ignore[arg-type]
        assert "hello" in str(ws.recv(timeout=5))


@pytest.mark.faults
@pytest.mark.parametrize("silent", [3, 20])
def test_clients_that_never_read_cost_a_healthy_client_little(
    served: tuple[ServeProcess, Path], silent: int
) -> None:
    server, _ = served
    _, alone = _watch(server.port, 1.5)
    rss_before = server.rss_bytes()
    sockets = [_silent_client(server.port) for _ in range(silent)]
    try:
        time.sleep(1.0)  # their buffers fill and their senders block
        _, beside = _watch(server.port, 2.0)
        health = httpx.get(f"{server.base_url}/api/health", timeout=5).json()
        time.sleep(1.0)
        growth = server.rss_bytes() - rss_before
    finally:
        for sock in sockets:
            sock.close()
    # The share of the loop's ticks the healthy client gets, not its wall-clock rate: on a
    # loaded machine the loop and the client slow down together, and the silent clients must
    # not take frames from the healthy one.
    baseline, share = _tick_share(alone), _tick_share(beside)
    assert share >= 0.9 * baseline, f"{share:.2f} vs {baseline:.2f} of the ticks"
    # They are connected and fall behind (getting fewer frames), never queueing them.
    assert health["stream_clients"] >= silent and health["stream_lagging"] >= silent
    assert growth < 10 * 1024 * 1024, f"memory grew {growth / 2**20:.1f} MiB"


@pytest.mark.faults
def test_a_killed_process_loses_at_most_about_a_second(served: tuple[ServeProcess, Path]) -> None:
    server, folder = served
    time.sleep(2.5)
    killed_ns = time.monotonic_ns()
    server.process.send_signal(signal.SIGKILL)
    server.process.wait(10)
    (part,) = folder.glob("*.mcap.part")
    last_ns = 0
    topics: dict[int, str] = {}
    data = part.read_bytes()
    try:
        for record in StreamReader(_Bytes(data), skip_magic=False).records:
            name = type(record).__name__
            if name == "Channel":
                topics[record.id] = record.topic  # type: ignore[attr-defined]
            elif name == "Message":
                last_ns = max(last_ns, record.log_time)  # type: ignore[attr-defined]
    except Exception:  # the file ends mid-record: everything before it counts
        pass
    assert {"/world", "/plan", "/radio/tx", "/params", "/stats"} <= set(topics.values())
    assert (killed_ns - last_ns) / 1e9 < 1.6


class _Bytes:
    def __init__(self, data: bytes) -> None:
        self.data, self.at = data, 0

    def read(self, n: int) -> bytes:
        out = self.data[self.at : self.at + n]
        self.at += len(out)
        return out

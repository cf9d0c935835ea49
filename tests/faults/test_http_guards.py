"""A real ``serve`` process against hostile HTTP: huge and endless bodies without the token and
with it, and the Host × Origin matrix of a DNS-rebinding page, on HTTP and WebSockets."""

from __future__ import annotations

import base64
import json
import os
import socket
import time
from collections.abc import Iterator

import pytest

from tests.console.servers import ServeProcess
from tests.faults.battery import FaultRecorder

pytestmark = [pytest.mark.slow, pytest.mark.faults]
GIB = 1024**3


@pytest.fixture(scope="module")
def server() -> Iterator[ServeProcess]:
    with ServeProcess("--no-record", "--viser-port", "-1") as process:
        yield process


def _request(port: int, head: str, body_chunks: Iterator[bytes] | None = None) -> tuple[int, str]:
    """Send ``head`` (and whatever of ``body_chunks`` the server takes) on a raw socket; the
    status and body of the answer, or (0, reason) when none came within 5 s."""
    with socket.create_connection(("127.0.0.1", port), timeout=5) as sock:
        sock.sendall(head.encode())
        body_chunks = body_chunks or iter(())
        sock.setblocking(False)
        answer = b""
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and b"\r\n\r\n" not in answer:
            try:
                answer += sock.recv(65536)
            except BlockingIOError:
                chunk = next(body_chunks, None)
                if chunk is None:
                    time.sleep(0.01)
                    continue
                try:
                    sock.send(chunk)
                except (BlockingIOError, BrokenPipeError, ConnectionResetError):
                    time.sleep(0.001)
            except ConnectionResetError:
                break
        sock.settimeout(1)
        try:
            while len(answer) < 65536 and (more := sock.recv(65536)):
                answer += more
        except (TimeoutError, ConnectionResetError):
            pass
    if not answer.startswith(b"HTTP/1.1 "):
        return 0, f"no answer ({answer[:80]!r})"
    head_part, _, rest = answer.partition(b"\r\n\r\n")
    return int(head_part.split()[1]), rest.decode(errors="replace")


def _head(port: int, method: str, path: str, extra: str = "", host: str | None = None) -> str:
    host = host or f"127.0.0.1:{port}"
    return f"{method} {path} HTTP/1.1\r\nHost: {host}\r\n{extra}Connection: close\r\n\r\n"


def _zeros(total: int, chunk: int = 1 << 20) -> Iterator[bytes]:
    block = b"0" * chunk
    for _ in range(total // chunk):
        yield block


def test_a_one_gib_body_without_the_token_is_refused_before_it_is_read(
    server: ServeProcess, faults: FaultRecorder
) -> None:
    """An unauthenticated 1 GiB PUT: refused at once (413 wins over 401), memory flat."""
    before = server.rss_bytes()
    length = f"Content-Type: application/json\r\nContent-Length: {GIB}\r\n"
    status, body = _request(
        server.port, _head(server.port, "PUT", "/api/params", length), _zeros(GIB)
    )
    grown = server.rss_bytes() - before
    assert status == 413, body
    assert grown < 50 * 1024**2
    faults.row("unauthenticated 1 GiB PUT /api/params", 1, f"nothing (413; RSS +{grown >> 20} MiB)")


def test_the_token_is_checked_before_the_body_is_parsed(server: ServeProcess) -> None:
    """Without the token a guarded route says 401 whatever the body holds (not 422)."""
    body = b"[" * 5000
    head = _head(
        server.port,
        "PUT",
        "/api/params",
        f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n",
    )
    status, answer = _request(server.port, head, iter([body]))
    assert status == 401, answer
    assert "Bearer" in json.loads(answer)["detail"]


def test_an_authenticated_body_over_the_limit_gets_413_before_it_is_read(
    server: ServeProcess, faults: FaultRecorder
) -> None:
    """An authenticated 19 MiB PUT: 413 before the body is read."""
    auth = f"Authorization: Bearer {server.token}\r\nContent-Type: application/json\r\n"
    status, body = _request(
        server.port,
        _head(server.port, "PUT", "/api/params", auth + f"Content-Length: {19 << 20}\r\n"),
    )
    assert status == 413, body
    assert "Content Too Large" in body
    faults.row("authenticated 19 MiB PUT (Content-Length)", 1, "nothing (413)")


def test_a_chunked_body_is_counted_as_it_streams_and_cut_at_the_limit(
    server: ServeProcess, faults: FaultRecorder
) -> None:
    """A chunked body with no length: 413 once it passes the limit."""
    auth = f"Authorization: Bearer {server.token}\r\nContent-Type: application/json\r\n"
    chunk = b"4000\r\n" + b" " * 0x4000 + b"\r\n"  # 16 KiB of JSON whitespace per chunk

    def chunks() -> Iterator[bytes]:
        yield b"1\r\n{\r\n"
        for _ in range(64):  # 1 MiB in all, far past 64 KiB
            yield chunk

    head = _head(server.port, "PUT", "/api/params", auth + "Transfer-Encoding: chunked\r\n")
    status, body = _request(server.port, head, chunks())
    assert status == 413, body
    health = _request(server.port, _head(server.port, "GET", "/api/health"))
    assert health[0] == 200
    faults.row("authenticated chunked 1 MiB PUT (no length)", 1, "nothing (413)")


def test_small_bodies_and_the_calibration_pages_larger_ones_still_work(
    server: ServeProcess,
) -> None:
    auth = f"Authorization: Bearer {server.token}\r\nContent-Type: application/json\r\n"
    body = json.dumps({"w_ball_field": 1.0}).encode()
    head = _head(server.port, "PUT", "/api/params", auth + f"Content-Length: {len(body)}\r\n")
    status, answer = _request(server.port, head, iter([body]))
    assert status in (200, 422), answer  # the route read and judged it
    samples = json.dumps({"class_name": "ball", "bgr": [[0, 100, 250]] * 20_000, "apply": False})
    head = _head(
        server.port,
        "POST",
        "/api/calibration/samples",
        auth + f"Content-Length: {len(samples)}\r\n",
    )
    assert len(samples) > 64 * 1024
    status, answer = _request(server.port, head, iter([samples.encode()]))
    assert status == 200, answer


HOSTS = {
    "127.0.0.1:{port}": True,
    "localhost:{port}": True,
    "[::1]:{port}": True,
    "LOCALHOST:{port}": True,
    "rebind.example:{port}": False,
    "127.0.0.1.nip.io:{port}": False,
    "": False,
}
ORIGINS = {
    None: True,
    "http://127.0.0.1:{port}": True,
    "http://localhost:{port}": True,
    "http://rebind.example:{port}": False,
    "null": False,
}


def _ws_status(port: int, host: str, origin: str | None) -> int:
    key = base64.b64encode(os.urandom(16)).decode()
    extra = f"Upgrade: websocket\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n" + (
        "" if origin is None else f"Origin: {origin}\r\n"
    )
    head = f"GET /ws/live HTTP/1.1\r\nHost: {host}\r\nConnection: Upgrade\r\n{extra}\r\n"
    with socket.create_connection(("127.0.0.1", port), timeout=5) as sock:
        sock.sendall(head.encode())
        answer = b""
        while b"\r\n" not in answer and (more := sock.recv(4096)):
            answer += more
    return int(answer.split()[1])


def test_host_and_origin_matrix(server: ServeProcess, faults: FaultRecorder) -> None:
    """Host × Origin: only this console's own names reach the state, the camera and the stream."""
    port = server.port
    wrong: list[str] = []
    tried = 0
    for host_t, host_ok in HOSTS.items():
        host = host_t.format(port=port)
        for path in ("/api/state", "/api/calibration/frame", "/api/health"):
            tried += 1
            status, _ = _request(port, _head(port, "GET", path, host=host or " "))
            if (status in (200, 503)) != host_ok:
                wrong.append(f"GET {path} Host {host!r}: {status}")
        for origin_t, origin_ok in ORIGINS.items():
            origin = None if origin_t is None else origin_t.format(port=port)
            tried += 1
            status = _ws_status(port, host or " ", origin)
            if (status == 101) != (host_ok and origin_ok):
                wrong.append(f"WS Host {host!r} Origin {origin!r}: {status}")
    assert not wrong, wrong
    faults.row("Host × Origin matrix (HTTP GET and WebSocket handshake)", tried)

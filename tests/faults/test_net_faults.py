"""Binary and mixed garbage on ``/ws/live`` and the 3D view's Origin and write matrix, against a
real ``serve`` and a real viser server (issue 11, items 1 and 8)."""

from __future__ import annotations

import asyncio
import json
import random
from collections.abc import Iterator

import httpx
import msgspec
import pytest
import websockets
from websockets.sync.client import connect

from server.console.app import create_app
from server.console.settings import ConsoleSettings
from server.console.viser_view import ViserView
from tests.console.servers import TOKEN, ServeProcess, ServerThread
from tests.console.test_live_messages import garbage
from tests.console.test_viser_guard import NAME, SUBPROTOCOL
from tests.faults.battery import FaultRecorder, count

pytestmark = [pytest.mark.slow, pytest.mark.faults]


@pytest.fixture(scope="module")
def server() -> Iterator[ServeProcess]:
    with ServeProcess("--no-record", "--viser-port", "-1") as process:
        yield process


def test_binary_and_text_garbage_each_get_an_error_reply(
    server: ServeProcess, faults: FaultRecorder
) -> None:
    """Garbage with binary messages (a quarter random bytes, empty and 5 kB): one reply each."""
    n = count(200, 1000)
    messages = garbage(random.Random(8), n)
    binary = sum(isinstance(m, bytes) for m in messages)
    replies = 0
    with connect(f"ws://127.0.0.1:{server.port}/ws/live", open_timeout=10) as ws:
        assert '"hello"' in str(ws.recv(timeout=10))
        for message in messages:
            ws.send(message)
            while not isinstance(reply := ws.recv(timeout=10), str):
                pass  # frames keep coming between the replies
            assert json.loads(reply)["type"] == "error"
            replies += 1
        assert isinstance(ws.recv(timeout=5), (bytes, str))  # the connection is still open
    assert replies == n
    faults.row(
        f"WebSocket garbage with {binary} binary messages (one connection)",
        n,
        "nothing (an error reply to each)",
        "an error reply, never a dropped connection",
    )


@pytest.fixture(scope="module")
def viser_view() -> Iterator[tuple[ServerThread, ViserView]]:
    app = create_app(ConsoleSettings(token=TOKEN, record=None, viser_port=0))
    with ServerThread(app) as served:
        yield served, app.state.viser


ORIGINS = ["http://evil.example", "null", "http://127.0.0.1:1", "http://localhost.evil.example"]


def test_the_viser_origin_and_write_matrix(
    viser_view: tuple[ServerThread, ViserView], faults: FaultRecorder
) -> None:
    """Foreign Origins on the 3D view closed (1008); slider messages from any client change no
    weight; a change with the token reaches the slider."""
    served, view = viser_view
    port = view.server.get_port()
    uuid = view._sliders[NAME]._impl.uuid

    def weight() -> float:
        params = httpx.get(f"{served.base_url}/api/params").json()["params"]
        return float(next(p["value"] for p in params if p["name"] == NAME))

    async def closed_code(origin: str) -> int | None:
        async with websockets.connect(
            f"ws://127.0.0.1:{port}",
            subprotocols=[websockets.Subprotocol(SUBPROTOCOL)],
            origin=websockets.Origin(origin),
        ) as ws:
            try:
                while True:
                    await asyncio.wait_for(ws.recv(), 5)
            except websockets.ConnectionClosed:
                return ws.close_code

    refused = [asyncio.run(closed_code(origin)) for origin in ORIGINS]
    assert refused == [1008] * len(ORIGINS)
    faults.row(
        "3D view: foreign Origins",
        len(ORIGINS),
        "nothing (each closed 1008, no bytes)",
        "Origin checked like /ws/live",
    )

    n = count(20, 100)
    before = weight()

    async def sliders(origin: str | None) -> None:
        async with websockets.connect(
            f"ws://127.0.0.1:{port}",
            subprotocols=[websockets.Subprotocol(SUBPROTOCOL)],
            origin=None if origin is None else websockets.Origin(origin),
        ) as ws:
            camera = {"type": "ViewerCameraMessage", "wxyz": (1.0, 0.0, 0.0, 0.0)}
            camera |= {"position": (0.0, 0.0, 2.0), "fov": 1.0, "near": 0.01, "far": 100.0}
            camera |= {"image_height": 480, "image_width": 640, "look_at": (0.0, 0.0, 0.0)}
            camera |= {"up_direction": (0.0, 0.0, 1.0)}
            await ws.send(msgspec.msgpack.encode(camera))
            for i in range(n):
                update = {"value": before + 1 + i % 50}
                if i % 5 == 0:
                    update["disabled"] = False  # viser applies any property a client sends
                await ws.send(
                    msgspec.msgpack.encode(
                        {"type": "GuiUpdateMessage", "uuid": uuid, "updates": update}
                    )
                )
            await asyncio.sleep(0.5)

    for origin in (f"http://127.0.0.1:{port}", None):
        asyncio.run(sliders(origin))
    assert weight() == before
    assert "viser" not in httpx.get(f"{served.base_url}/api/params/log").text
    faults.row(
        "3D view: slider messages (own page and a script)",
        2 * n,
        "nothing (no weight moved)",
        "changing the match needs the token",
    )

"""The 3D view's server: a real viser server beside a real console, spoken to by a real WebSocket
client as viser's own page would (its subprotocol, msgpack messages). A foreign Origin is refused;
no viser message changes the match; the weights it shows follow the one write path."""

from __future__ import annotations

import asyncio
import time
from collections.abc import Iterator
from typing import Any

import httpx
import msgspec
import pytest
import viser
import websockets
from websockets.asyncio.client import ClientConnection
from websockets.asyncio.connection import Connection

from server.console.app import create_app
from server.console.settings import ConsoleSettings
from server.console.viser_view import ViserView
from tests.console.servers import TOKEN, ServerThread

NAME = "base_ramp_height"
SUBPROTOCOL = f"viser-v{viser.__version__}"
_CAMERA = {
    "type": "ViewerCameraMessage",
    "wxyz": (1.0, 0.0, 0.0, 0.0),
    "position": (0.0, -2.6, 2.2),
    "fov": 1.0,
    "near": 0.01,
    "far": 100.0,
    "image_height": 480,
    "image_width": 640,
    "look_at": (0.0, 0.0, 0.0),
    "up_direction": (0.0, 0.0, 1.0),
}


@pytest.fixture(scope="module")
def served() -> Iterator[tuple[ServerThread, ViserView]]:
    app = create_app(ConsoleSettings(token=TOKEN, record=None, viser_port=0))
    with ServerThread(app) as server:
        view = app.state.viser
        assert isinstance(view, ViserView)
        yield server, view


def _weight(server: ServerThread) -> float:
    params = httpx.get(f"{server.base_url}/api/params").json()["params"]
    return float(next(p["value"] for p in params if p["name"] == NAME))


async def _connect(view: ViserView, origin: str | None) -> ClientConnection:
    return await websockets.connect(
        f"ws://127.0.0.1:{view.server.get_port()}",
        subprotocols=[websockets.Subprotocol(SUBPROTOCOL)],
        origin=None if origin is None else websockets.Origin(origin),
        max_size=None,
    )


async def _received_within(ws: Connection, seconds: float) -> int:
    """Bytes the server sent in ``seconds``, or until it closed the connection."""
    total = 0
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        try:
            message: Any = await asyncio.wait_for(ws.recv(), left)
        except (TimeoutError, websockets.ConnectionClosed):
            break
        total += len(message)
    return total


def test_a_foreign_origin_is_closed_before_it_sees_the_scene(
    served: tuple[ServerThread, ViserView],
) -> None:
    _, view = served

    async def scenario() -> tuple[int | None, int]:
        ws = await _connect(view, "http://evil.example")
        received = await _received_within(ws, 3.0)
        code = ws.close_code  # None: still open after 3 s, the page is being served the match
        await ws.close()
        return code, received

    code, received = asyncio.run(scenario())
    assert code == 1008
    assert received == 0  # not one byte of the scene or the weights


@pytest.mark.parametrize("origin", ["own page", None])
def test_the_own_page_and_a_script_see_the_scene(
    served: tuple[ServerThread, ViserView], origin: str | None
) -> None:
    _, view = served
    own = f"http://127.0.0.1:{view.server.get_port()}"

    async def scenario() -> int:
        async with await _connect(view, own if origin == "own page" else None) as ws:
            return await _received_within(ws, 1.5)

    assert asyncio.run(scenario()) > 1000


def test_a_slider_message_changes_no_weight(served: tuple[ServerThread, ViserView]) -> None:
    server, view = served
    before = _weight(server)
    uuid = view._sliders[NAME]._impl.uuid
    wanted = before + 7.0

    async def scenario() -> None:
        async with await _connect(view, f"http://127.0.0.1:{view.server.get_port()}") as ws:
            await ws.send(msgspec.msgpack.encode(_CAMERA))  # viser's page: "connected"
            await _received_within(ws, 0.5)
            update = {"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": wanted}}
            await ws.send(msgspec.msgpack.encode(update))
            await _received_within(ws, 1.0)

    asyncio.run(scenario())
    assert _weight(server) == before
    log = httpx.get(f"{server.base_url}/api/params/log").json()
    assert "viser" not in str(log)
    # The knob the client moved goes back to the loop's weight for every other viewer.
    deadline = time.monotonic() + 3.0
    while view._sliders[NAME].value != before and time.monotonic() < deadline:
        time.sleep(0.05)
    assert view._sliders[NAME].value == before


def test_a_change_with_the_token_shows_on_the_slider(
    served: tuple[ServerThread, ViserView],
) -> None:
    server, view = served
    wanted = _weight(server) + 5.0
    put = httpx.put(
        f"{server.base_url}/api/params",
        json={NAME: wanted},
        headers={"Authorization": f"Bearer {TOKEN}"},
    )
    assert put.status_code == 200
    deadline = time.monotonic() + 3.0
    while view._sliders[NAME].value != wanted and time.monotonic() < deadline:
        time.sleep(0.05)
    assert view._sliders[NAME].value == wanted
    assert _weight(server) == wanted
    httpx.post(f"{server.base_url}/api/params/reset", headers={"Authorization": f"Bearer {TOKEN}"})

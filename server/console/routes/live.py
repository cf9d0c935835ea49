"""``WS /ws/live``: a hello, then one frame per tick, latest wins (docs/console.md)."""

from __future__ import annotations

import asyncio
import contextlib
import json

from fastapi import APIRouter, WebSocket, WebSocketDisconnect, status
from pydantic import ValidationError

from server.console import views
from server.console.runtime import Console
from server.console.schemas import StreamError, Subscribe, Subscribed
from server.console.security import origin_allowed
from server.console.stream import Client

router = APIRouter()
MAX_CLIENT_MESSAGE_BYTES = 4096
BINARY_REFUSED = "binary messages are not read: send a JSON text message (subscribe)"


@router.websocket("/ws/live")
async def live(websocket: WebSocket) -> None:
    console: Console | None = getattr(websocket.app.state, "console", None)
    if console is None or not origin_allowed(websocket, console.settings.allowed_origins):
        # Closing before accepting refuses the handshake (HTTP 403).
        await websocket.close(code=status.WS_1008_POLICY_VIOLATION)
        return
    await websocket.accept()
    hub = console.hub
    client = hub.join()
    closed = asyncio.Event()
    reader = asyncio.create_task(_read(websocket, console, client, closed))
    try:
        await websocket.send_text(views.hello(console).model_dump_json())
        while not closed.is_set():
            message = await _next_or_closed(client, closed)
            if message is None:
                break
            await websocket.send_bytes(message)
    except (WebSocketDisconnect, RuntimeError, OSError):
        pass  # the client went away mid-send
    finally:
        hub.leave(client)
        reader.cancel()
        with contextlib.suppress(asyncio.CancelledError, Exception):
            await reader


async def _next_or_closed(client: Client, closed: asyncio.Event) -> bytes | None:
    frame = asyncio.ensure_future(client.next())
    gone = asyncio.ensure_future(closed.wait())
    done, pending = await asyncio.wait({frame, gone}, return_when=asyncio.FIRST_COMPLETED)
    for task in pending:
        task.cancel()
    return frame.result() if frame in done else None


async def _read(
    websocket: WebSocket, console: Console, client: Client, closed: asyncio.Event
) -> None:
    """Subscriptions from the client; anything else gets an error message, never a crash."""
    try:
        while True:
            message = await websocket.receive()
            if message["type"] == "websocket.disconnect":
                break
            text = message.get("text")
            if text is None:
                # A binary message: answered, not read (receive_text would end the connection).
                reply: Subscribed | StreamError = StreamError(message=BINARY_REFUSED)
            else:
                reply = _handle(console, client, text)
            # json.dumps, as before the models: the same text on the wire.
            await websocket.send_text(json.dumps(reply.model_dump(mode="json")))
    except (WebSocketDisconnect, RuntimeError, KeyError, OSError):
        pass
    finally:
        closed.set()
        client.wake.set()


def _handle(console: Console, client: Client, text: str) -> Subscribed | StreamError:
    if len(text) > MAX_CLIENT_MESSAGE_BYTES:
        return StreamError(message=f"messages are at most {MAX_CLIENT_MESSAGE_BYTES} bytes")
    try:
        request = Subscribe.model_validate_json(text)
    except ValidationError as error:
        first = error.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "message"
        return StreamError(message=f"{where}: {first['msg']}")
    accepted, rejected = console.hub.subscribe(client, list(request.fields))
    return Subscribed(fields=accepted, rejected=rejected)

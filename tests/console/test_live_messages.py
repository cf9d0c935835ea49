"""What a client sends on ``/ws/live``, answered on a real server: a binary message or garbage
gets the stream's error reply and the connection goes on; subscriptions are bounded in total."""

from __future__ import annotations

import json
import random
from collections.abc import Iterator
from typing import Any

import pytest
from websockets.sync.client import ClientConnection, connect

from server.console.app import create_app
from server.console.settings import ConsoleSettings
from server.console.stream import MAX_WORKING_FIELDS
from tests.console.servers import TOKEN, ServerThread


@pytest.fixture(scope="module")
def server() -> Iterator[ServerThread]:
    app = create_app(ConsoleSettings(token=TOKEN, record=None, viser_port=-1))
    with ServerThread(app) as served:
        yield served


def _live(server: ServerThread) -> ClientConnection:
    ws = connect(f"ws://127.0.0.1:{server.port}/ws/live", open_timeout=10)
    hello = ws.recv(timeout=10)
    assert '"type":"hello"' in str(hello)
    return ws


def _reply(ws: ClientConnection) -> dict[str, Any]:
    """The next text message (frames, which are binary, are skipped)."""
    while True:
        message = ws.recv(timeout=5)
        if isinstance(message, str):
            reply: dict[str, Any] = json.loads(message)
            return reply


def garbage(rng: random.Random, n: int) -> list[str | bytes]:
    """Binary messages (empty, random, oversized), non-JSON text, JSON of the wrong shape."""
    texts = ["", "{", "null", "[]", '{"type":"subscribe"}', '{"type":"x","fields":[]}', "\x00"]
    out: list[str | bytes] = []
    for i in range(n):
        pick = i % 4
        if pick == 0:
            out.append(rng.randbytes(rng.randrange(0, 300)))
        elif pick == 1:
            out.append(rng.choice(texts))
        elif pick == 2:
            out.append("".join(chr(rng.randrange(32, 0x2FF)) for _ in range(rng.randrange(40))))
        else:
            out.append(b"\x00" * 5000 if i % 8 == 3 else '{"fields": 7}')
    return out


def test_a_binary_message_gets_an_error_reply_and_the_stream_goes_on(
    server: ServerThread,
) -> None:
    with _live(server) as ws:
        ws.send(b"\x01\x02\x03")
        reply = _reply(ws)
        assert reply["type"] == "error" and "binary" in reply["message"]
        ws.send(json.dumps({"type": "subscribe", "fields": ["kick_to"]}))
        assert _reply(ws) == {"type": "subscribed", "fields": ["kick_to"], "rejected": {}}
        assert isinstance(ws.recv(timeout=5), bytes)  # frames still come


def test_every_garbage_message_is_answered_and_nothing_is_dropped(server: ServerThread) -> None:
    messages = garbage(random.Random(11), 200)
    with _live(server) as ws:
        for message in messages:
            ws.send(message)
            assert _reply(ws)["type"] == "error"
        ws.send(json.dumps({"type": "subscribe", "fields": []}))
        assert _reply(ws)["type"] == "subscribed"


def test_working_fields_are_bounded_for_all_viewers_together(server: ServerThread) -> None:
    first, second = _live(server), _live(server)
    try:
        per_robot = [f"attack_goto/{i}" for i in range(1, 6)] + [f"defend_goto/{i}" for i in (1, 2)]
        first.send(json.dumps({"type": "subscribe", "fields": ["kick_to", *per_robot]}))
        took = _reply(first)
        assert len(took["fields"]) == MAX_WORKING_FIELDS
        over = [key for key in ["kick_to", *per_robot] if key not in took["fields"]]
        assert all("at most" in took["rejected"][key] for key in over)
        # Another viewer shares the fields already inspected (elements too), and nothing more.
        shared = [f"{took['fields'][0]}:nope", took["fields"][1], "action_selection"]
        second.send(json.dumps({"type": "subscribe", "fields": shared}))
        reply = _reply(second)
        assert reply["fields"] == shared[:2]
        assert f"{MAX_WORKING_FIELDS} working fields" in reply["rejected"]["action_selection"]
        first.close()
        # The first viewer gone, its fields are free again.
        second.send(json.dumps({"type": "subscribe", "fields": ["action_selection"]}))
        for _ in range(20):
            reply = _reply(second)
            if reply["fields"]:
                break
            second.send(json.dumps({"type": "subscribe", "fields": ["action_selection"]}))
        assert reply["fields"] == ["action_selection"]
    finally:
        first.close()
        second.close()

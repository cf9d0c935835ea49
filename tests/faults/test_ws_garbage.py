"""Garbage on ``/ws/live`` from a real client to a real ``serve``: every text message gets a reply
(an error naming the problem, or the subscription), the connection and the stream carry on, and a
message past the size limit closes only that connection (1009). Binary messages are another
case (issue 11, item 8) and not sent here."""

from __future__ import annotations

import json
import random
import time
from collections.abc import Iterator

import pytest
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from tests.console.servers import ServeProcess
from tests.faults.battery import FaultRecorder, count

pytestmark = [pytest.mark.slow, pytest.mark.faults]


@pytest.fixture(scope="module")
def server() -> Iterator[ServeProcess]:
    with ServeProcess("--no-record", "--viser-port", "-1") as process:
        yield process


def _garbage(rng: random.Random) -> str:
    """One hostile text message, of a kind picked at random."""
    kind = rng.randrange(10)
    if kind == 0:  # random code points, controls and surrogate-free unicode
        return "".join(
            chr(rng.choice([rng.randrange(32), rng.randrange(0xD7FF)]))
            for _ in range(rng.randrange(1, 200))
        )
    if kind == 1:  # JSON cut short
        return json.dumps({"type": "subscribe", "fields": ["attack_goto/2"]})[
            : rng.randrange(1, 40)
        ]
    if kind == 2:  # deeply nested
        depth = rng.choice([50, 500, 2000])
        return "[" * depth + "]" * depth
    if kind == 3:  # the right shape with wrong types
        return json.dumps({"type": "subscribe", "fields": rng.choice([None, 1, "x", [1, 2], {}])})
    if kind == 4:  # an unknown type
        return json.dumps({"type": rng.choice(["hello", "halt", "", "SUBSCRIBE"]), "fields": []})
    if kind == 5:  # near and past the 4096-byte message bound
        return json.dumps({"type": "subscribe", "fields": ["x" * rng.randrange(3000, 6000)]})
    if kind == 6:  # many bad keys
        keys = ["".join(rng.choices("abc/_0123456789", k=rng.randrange(1, 30))) for _ in range(300)]
        return json.dumps({"type": "subscribe", "fields": keys})
    if kind == 7:  # numbers JSON cannot hold, NaN, huge integers
        return rng.choice(["NaN", "1e999999", "9" * 4000, "-Infinity", '{"type": 1e400}'])
    if kind == 8:  # JSON that is not an object
        return rng.choice(["null", "true", "[]", '"subscribe"', "0"])
    return json.dumps({"type": "subscribe", "fields": ["attack_goto/2"], "extra": "x"})


def test_a_thousand_garbage_messages_get_replies_and_the_stream_goes_on(
    server: ServeProcess, faults: FaultRecorder
) -> None:
    """Garbage text on /ws/live: a reply to each, the connection and the frames carry on."""
    n = count(200, 1000)
    rng = random.Random(11)
    replies: list[dict[str, object]] = []
    frames = 0
    with connect(f"ws://127.0.0.1:{server.port}/ws/live", open_timeout=10) as ws:
        assert '"hello"' in str(ws.recv(timeout=10))
        for _ in range(n):
            ws.send(_garbage(rng))
            while True:  # frames keep coming between the replies
                message = ws.recv(timeout=10)
                if isinstance(message, bytes):
                    frames += 1
                    continue
                replies.append(json.loads(message))
                break
        ws.send(json.dumps({"type": "subscribe", "fields": ["attack_goto/2"]}))
        end = time.monotonic() + 2
        after = 0
        while time.monotonic() < end:
            if isinstance(ws.recv(timeout=5), bytes):
                after += 1
    kinds = {str(r.get("type")) for r in replies}
    assert len(replies) == n
    assert kinds <= {"error", "subscribed"}, kinds
    assert all(r.get("message") for r in replies if r["type"] == "error")
    assert all(len(json.dumps(r)) < 20_000 for r in replies)
    assert after > 20  # the stream still runs for this client
    faults.row("WebSocket garbage text messages (one connection)", n, "nothing (a reply to each)")


def test_a_message_past_the_size_limit_closes_only_its_connection(
    server: ServeProcess, faults: FaultRecorder
) -> None:
    """A 1 MiB text message: that connection is closed with 1009, others keep streaming."""
    url = f"ws://127.0.0.1:{server.port}/ws/live"
    with (
        connect(url, open_timeout=10) as bystander,
        connect(url, open_timeout=10, max_size=None) as ws,
    ):
        ws.recv(timeout=10)
        ws.send("x" * (1 << 20))
        code = None
        try:
            while True:
                ws.recv(timeout=10)
        except ConnectionClosed as closed:
            code = closed.rcvd.code if closed.rcvd else None
        bystander.recv(timeout=10)
        got = sum(isinstance(bystander.recv(timeout=5), bytes) for _ in range(10))
    assert code == 1009
    assert got == 10
    faults.row("a 1 MiB WebSocket message", 1, "nothing (1009 for that client only)")

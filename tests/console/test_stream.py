"""The live stream's latest-wins broadcaster and its subscriptions."""

from __future__ import annotations

import asyncio

from server.console.stream import Broadcaster
from server.console.ticks import Tick
from server.console.wire import decode_frame


def test_a_client_that_does_not_read_gets_only_the_newest_frame(ticks: list[Tick]) -> None:
    async def scenario() -> tuple[int, int, int]:
        hub = Broadcaster()
        hub.attach(asyncio.get_running_loop())
        slow, fast = hub.join(), hub.join()
        got_fast = 0
        for tick in ticks[:30]:
            hub.publish(tick)
            await asyncio.sleep(0)  # the wake-up runs
            await fast.next()
            got_fast += 1
        newest = decode_frame(await slow.next())[0]["seq"]
        return got_fast, newest, slow.frames_sent

    got_fast, newest, slow_sent = asyncio.run(scenario())
    assert got_fast == 30
    assert newest == ticks[29].seq and slow_sent == 1  # no backlog: one frame, the newest


def test_subscriptions_are_bounded_and_checked(ticks: list[Tick]) -> None:
    hub = Broadcaster()
    client = hub.join()
    # Twelve elements of one working field: one inspection, but only 8 keys per client.
    keys: list[object] = [f"attack_goto/1:e{i}" for i in range(12)] + ["nope", "kick_to"]
    accepted, rejected = hub.subscribe(client, keys)
    assert len(accepted) == 8 and "nope" in rejected and "attack_goto/1:e9" in rejected
    assert hub.wanted_fields() == {("attack_goto", 1)}
    assert hub.wants_fields()
    hub.leave(client)
    assert not hub.wants_fields()

"""The live stream's frame format and its latest-wins broadcaster."""

from __future__ import annotations

import asyncio

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from server.console.clock import ManualClock
from server.console.loop import MatchLoop
from server.console.sim_source import SimSource, sim_radio
from server.console.stream import (
    Broadcaster,
    SubscriptionError,
    decode_frame,
    encode_tick,
    parse_field_key,
    quantise,
)
from server.console.ticks import Tick


class _Wanting:
    def publish(self, tick: Tick) -> None:
        return None

    def wants_fields(self) -> bool:
        return True


@pytest.fixture(scope="module")
def ticks() -> list[Tick]:
    sim = SimSource()
    clock = ManualClock()
    loop = MatchLoop(
        sim, sim.calibration(), sim_radio(sim), sim=sim, clock=clock, publisher=_Wanting()
    )
    out = []
    for _ in range(60):
        out.append(loop.tick())
        clock.advance(loop.period_ns)
    return out


@settings(max_examples=60, deadline=None)
@given(
    arrays(
        np.float64,
        st.tuples(st.integers(2, 40), st.integers(2, 40)),
        elements=st.floats(-1e4, 1e4, allow_nan=False),
    )
)
def test_quantised_grids_are_within_half_a_step(grid: np.ndarray) -> None:
    lo, hi, q = quantise(grid)
    assert q.dtype == np.uint8 and q.shape == grid.shape
    back = lo + q.astype(np.float64) * (hi - lo) / 255.0
    step = (hi - lo) / 255.0
    assert np.all(np.abs(back - grid) <= step / 2 + 1e-3 * max(1.0, abs(hi), abs(lo)))


def test_a_frame_with_world_plan_and_one_field_is_under_2_kb(ticks: list[Tick]) -> None:
    tick = ticks[-1]
    assert tick.plan is not None and tick.fields is not None
    encoded = encode_tick(tick, frozenset({"attack_goto/2"}))
    message = encoded.message(("attack_goto/2",))
    assert len(message) <= 2048
    body, grids = decode_frame(message)
    assert body["seq"] == tick.seq and body["plan"]["mode"] == tick.plan.mode.value
    home = {row[0]: row for row in body["world"]["home"]}
    for robot in tick.world.home:
        assert abs(home[robot.id][1] - robot.x_m * 1000) <= 0.5
    exact = tick.fields.attack_goto[2].total
    assert grids["attack_goto/2"].shape == (16, 30)
    assert np.max(np.abs(grids["attack_goto/2"] - exact)) <= (exact.max() - exact.min()) / 500
    # Clients that asked for nothing share one message without grids.
    plain = encoded.message(())
    assert plain is encoded.message(()) and decode_frame(plain)[1] == {}


def test_elements_are_streamed_by_name(ticks: list[Tick]) -> None:
    tick = ticks[-1]
    assert tick.fields is not None and tick.fields.kick_to is not None
    names = [name for name, _ in tick.fields.kick_to.elements]
    key = f"kick_to:{names[0]}"
    _, grids = decode_frame(encode_tick(tick, frozenset({key})).message((key,)))
    element = tick.fields.kick_to.elements[0][1]
    assert np.allclose(grids[key], element, atol=(np.ptp(element) or 1.0) / 500)


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("kick_to/2", "without a robot"),
        ("attack_goto", "per robot"),
        ("potential", "expected"),
        (7, "must be a string"),
        ("attack_goto/1:" + "x" * 80, "expected"),
    ],
)
def test_bad_field_keys_are_named(text: object, why: str) -> None:
    with pytest.raises(SubscriptionError, match=why):
        parse_field_key(text)


@pytest.mark.parametrize(
    ("data", "why"),
    [
        (b"", "at least"),
        (b"XX\x01\x00\x00\x00\x00\x00", "not a v1 frame"),
        (b"MF\x01\x00\x02\x00\x00\x00{}junk", "left over"),
    ],
)
def test_a_damaged_frame_is_refused(data: bytes, why: str) -> None:
    with pytest.raises(ValueError, match=why):
        decode_frame(data)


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
    keys: list[object] = [f"attack_goto/{i}" for i in range(12)] + ["nope", "kick_to"]
    accepted, rejected = hub.subscribe(client, keys)
    assert len(accepted) == 8 and "nope" in rejected and "attack_goto/9" in rejected
    assert hub.wants_fields()
    hub.leave(client)
    assert not hub.wants_fields()

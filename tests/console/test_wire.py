"""The stream's wire encoding: quantised grids, the binary frame layout, and the frame body's JSON
against its model (the dashboard's types are generated from that model)."""

from __future__ import annotations

import numpy as np
import orjson
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from server.console.schemas import FrameBody
from server.console.ticks import Tick
from server.console.wire import decode_frame, encode_tick, frame_body, quantise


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


def test_every_frame_body_is_the_models_json_byte_for_byte(ticks: list[Tick]) -> None:
    """The loop builds the body as a dict for speed; it must be exactly what the model says."""
    keys = frozenset({"kick_to", "attack_goto/2", "defend_goto/3:clear path"})
    bodies = [decode_frame(encode_tick(t, keys).message(tuple(sorted(keys))))[0] for t in ticks]
    assert any("sim" in b for b in bodies) and any("chosen" in b for b in bodies)
    assert any(b["plan"] is not None for b in bodies)
    for tick, body in zip(ticks, bodies, strict=True):
        model = FrameBody.model_validate(body, strict=False)
        assert model.model_dump_json(exclude_unset=True).encode() == orjson.dumps(body)
        assert FrameBody.model_validate(frame_body(tick)).seq == tick.seq


def test_a_frame_body_missing_a_field_is_not_the_model() -> None:
    """The model is strict about what a frame must carry, so the byte test above can fail."""
    with pytest.raises(ValueError, match="world"):
        FrameBody.model_validate({"type": "frame", "seq": 1})

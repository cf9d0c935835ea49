"""Replay of a real recording: every frame the loop published comes back byte for byte (fields
included), in order, at its time; what-if with the recorded weights changes nothing; the replay
stream obeys play, pause, seek, speed and step; bookmarks need the token."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from fastapi.testclient import TestClient
from starlette.testclient import WebSocketTestSession

from server.console.replay import ReplaySession, with_fields
from server.console.wire import decode_frame, encode_tick
from server.recording.reader import RecordingReader
from tests.console.servers import TOKEN
from tests.replay.conftest import Recorded

KEYS = ("kick_to", "attack_goto/1", "defend_goto/2", "kick_to:base field")


def test_every_published_frame_replays_byte_for_byte_in_order(recorded: Recorded) -> None:
    with RecordingReader(recorded.path) as reader:
        _compare_every_frame(recorded, reader)


def _compare_every_frame(recorded: Recorded, reader: RecordingReader) -> None:
    replayed = list(reader.records())
    assert [r.seq for r in replayed] == [t.seq for t in recorded.published]
    assert [r.t_ns for r in replayed] == [t.t_ns for t in recorded.published]
    session = ReplaySession(reader)
    session.keys = KEYS
    with_fields = 0
    for live in recorded.published:
        tick = reader.tick_at(live.t_ns)
        assert tick is not None
        assert tick.seq == live.seq
        expected = encode_tick(live, frozenset(KEYS)).message(KEYS)
        assert session.frame(tick) == expected
        _, grids = decode_frame(expected)
        with_fields += bool(grids)
    assert with_fields > len(recorded.published) // 2  # the fields were compared, not skipped


def test_replayed_working_fields_equal_the_live_ones_exactly(recorded: Recorded) -> None:
    with RecordingReader(recorded.path) as reader:
        _compare_fields(recorded, reader)


def _compare_fields(recorded: Recorded, reader: RecordingReader) -> None:
    session = ReplaySession(reader)
    live = next(t for t in recorded.published[300:] if t.fields is not None)
    tick = reader.tick_at(live.t_ns)
    assert tick is not None
    replayed = with_fields(tick).fields
    assert replayed is not None
    assert live.fields is not None
    assert live.fields.kick_to is not None
    assert replayed.kick_to is not None
    assert np.array_equal(replayed.kick_to.total, live.fields.kick_to.total)
    for rid, field in live.fields.attack_goto.items():
        assert np.array_equal(replayed.attack_goto[rid].total, field.total)
        assert replayed.attack_goto[rid].chosen == field.chosen
    assert session.source is reader


def test_the_recording_lists_its_events_and_serves_a_frame(
    recorded: Recorded, review: TestClient
) -> None:
    listing = review.get("/api/recordings").json()["recordings"]
    entry = next(r for r in listing if r["name"] == recorded.path.name)
    assert entry["status"] == "finished"
    assert entry["reason"] is None
    assert entry["duration_s"] == round((entry["end_ns"] - entry["start_ns"]) / 1e9, 3)
    assert entry["score"] == {"for": 1, "against": 0}
    events = review.get(f"/api/recordings/{recorded.path.name}/events").json()["events"]
    kinds = [e["kind"] for e in events]
    for kind in ("params", "paused", "running", "failure", "halted", "goal_for"):
        assert kind in kinds
    live = recorded.published[333]
    frame = review.get(
        f"/api/recordings/{recorded.path.name}/frame", params={"t_ns": live.t_ns + 1}
    ).json()
    assert frame["seq"] == live.seq
    assert frame["t_ns"] == live.t_ns
    assert frame["params"]["base_ramp_height"] == 55.0  # the weights in force then


def _whatif(review: TestClient, name: str, body: dict[str, Any]) -> dict[str, Any]:
    response = review.post(f"/api/recordings/{name}/whatif", json=body)
    assert response.status_code == 200, response.text
    result: dict[str, Any] = response.json()
    return result


def test_whatif_with_the_recorded_weights_changes_nothing(
    recorded: Recorded, review: TestClient
) -> None:
    result = _whatif(review, recorded.path.name, {})
    planned = sum(1 for t in recorded.published if t.plan is not None and t.coordination)
    assert result["frames_planned"] == planned > 400
    assert result["frames_changed"] == 0
    assert result["changed_fraction"] == 0.0
    assert result["frames"] == []


def test_whatif_with_a_changed_weight_reports_how_often_each_robot_changes(
    recorded: Recorded, review: TestClient
) -> None:
    result = _whatif(review, recorded.path.name, {"params": {"kick_opponent_height": 300.0}})
    assert 0.0 < result["changed_fraction"] <= 1.0
    assert result["frames_changed"] == len(result["frames"])
    per_robot = result["per_robot"]
    assert any(r["changed"] > 0 for r in per_robot.values())
    frame = result["frames"][0]
    assert frame["changed"]
    assert frame["recorded"] != frame["replanned"]
    one = _whatif(
        review,
        recorded.path.name,
        {"t_ns": frame["t_ns"], "params": {"kick_opponent_height": 300.0}},
    )
    assert one["frames"][0]["changed_robots"] == frame["changed_robots"]


def test_whatif_refuses_an_unknown_or_out_of_range_weight(
    recorded: Recorded, review: TestClient
) -> None:
    for params in ({"no_such_weight": 1.0}, {"kick_opponent_height": -5.0}):
        response = review.post(
            f"/api/recordings/{recorded.path.name}/whatif", json={"params": params}
        )
        assert response.status_code == 422
        assert next(iter(params)) in response.text


def _text(ws: WebSocketTestSession) -> dict[str, Any]:
    message: dict[str, Any] = json.loads(ws.receive_text())
    return message


def _frame(ws: WebSocketTestSession) -> dict[str, Any]:
    body, _ = decode_frame(ws.receive_bytes())
    return body


def test_the_replay_stream_seeks_steps_and_plays(recorded: Recorded, review: TestClient) -> None:
    ticks = recorded.published
    with review.websocket_connect(f"ws://127.0.0.1/ws/replay?name={recorded.path.name}") as ws:
        hello = _text(ws)
        assert hello["type"] == "hello"
        assert hello["replay"]["start_ns"] == ticks[0].t_ns
        assert hello["replay"]["end_ns"] >= ticks[-1].t_ns
        assert _frame(ws)["seq"] == ticks[0].seq  # the first frame comes with the hello
        ws.send_text(json.dumps({"op": "seek", "t_ns": ticks[100].t_ns + 5}))
        assert _text(ws)["t_ns"] == ticks[100].t_ns + 5
        assert _frame(ws)["seq"] == ticks[100].seq
        ws.send_text(json.dumps({"op": "step", "frames": 1}))
        _text(ws)
        assert _frame(ws)["seq"] == ticks[101].seq
        ws.send_text(json.dumps({"op": "step", "frames": -2}))
        _text(ws)
        assert _frame(ws)["seq"] == ticks[99].seq
        ws.send_text(json.dumps({"op": "speed", "speed": 32}))
        assert "outside" in _text(ws)["message"]
        ws.send_text(json.dumps({"op": "rewind"}))
        assert _text(ws)["type"] == "error"
        ws.send_bytes(b"\x00\x01")
        assert _text(ws)["type"] == "error"  # an error reply, not a dropped connection
        ws.send_text(json.dumps({"op": "seek", "t_ns": ticks[-30].t_ns}))
        _text(ws)
        _frame(ws)
        ws.send_text(json.dumps({"op": "speed", "speed": 16}))
        assert _text(ws)["speed"] == 16
        ws.send_text(json.dumps({"op": "play"}))
        assert _text(ws)["playing"] is True
        seqs = []
        while True:
            message = ws.receive()
            if message.get("bytes") is not None:
                seqs.append(decode_frame(message["bytes"])[0]["seq"])
                continue
            status = json.loads(message["text"])
            if status.get("ended"):
                break
        assert seqs == sorted(seqs)
        assert seqs[-1] == ticks[-1].seq


def test_a_frame_carries_the_subscribed_fields_in_replay(
    recorded: Recorded, review: TestClient
) -> None:
    with review.websocket_connect(f"ws://127.0.0.1/ws/replay?name={recorded.path.name}") as ws:
        _text(ws)
        _frame(ws)
        ws.send_text(json.dumps({"type": "subscribe", "fields": ["kick_to", "nonsense"]}))
        reply = _text(ws)
        assert reply["fields"] == ["kick_to"]
        assert "nonsense" in reply["rejected"]
        _, grids = decode_frame(ws.receive_bytes())  # the frame under the cursor, again
        assert set(grids) == {"kick_to"}
        ws.send_text(json.dumps({"op": "seek", "t_ns": recorded.published[400].t_ns}))
        _text(ws)
        data = ws.receive_bytes()
        body, grids = decode_frame(data)
        assert body["seq"] == recorded.published[400].seq
        assert set(grids) == {"kick_to"}


def test_bookmarks_need_the_token_and_show_in_the_events(
    recorded: Recorded, review: TestClient
) -> None:
    name = recorded.path.name
    t_ns = recorded.published[50].t_ns
    body = {"t_ns": t_ns, "label": "nice pass"}
    assert review.post(f"/api/recordings/{name}/bookmarks", json=body).status_code == 401
    headers = {"Authorization": f"Bearer {TOKEN}"}
    response = review.post(f"/api/recordings/{name}/bookmarks", json=body, headers=headers)
    assert response.status_code == 200
    events = review.get(f"/api/recordings/{name}/events").json()["events"]
    assert {"t_ns": t_ns, "kind": "bookmark", "detail": "nice pass"} in events


def test_the_plots_series_follows_the_ticks_and_exports_csv(
    recorded: Recorded, review: TestClient
) -> None:
    name = recorded.path.name
    lo, hi = recorded.published[100].t_ns, recorded.published[159].t_ns
    body = review.get(f"/api/recordings/{name}/series", params={"from_ns": lo, "to_ns": hi}).json()
    assert [r[0] for r in body["rows"]] == [t.t_ns for t in recorded.published[100:160]]
    column = body["columns"].index("plan_us")
    assert body["rows"][0][column] == round(recorded.published[100].timings["plan"].last_us, 1)
    response = review.get(f"/api/recordings/{name}/series.csv", params={"from_ns": lo, "to_ns": hi})
    assert response.headers["content-type"].startswith("text/csv")
    lines = response.text.splitlines()
    assert lines[0].startswith("t_ns,seq,ball_speed_mps,possession")
    assert len(lines) == 61


def test_playing_backwards_ends_at_the_start(recorded: Recorded, review: TestClient) -> None:
    ticks = recorded.published
    with review.websocket_connect(f"ws://127.0.0.1/ws/replay?name={recorded.path.name}") as ws:
        _text(ws)
        _frame(ws)
        ws.send_text(json.dumps({"op": "seek", "t_ns": ticks[20].t_ns}))
        _text(ws)
        _frame(ws)
        ws.send_text(json.dumps({"op": "speed", "speed": -16}))
        _text(ws)
        ws.send_text(json.dumps({"op": "play"}))
        _text(ws)
        seqs = []
        while True:
            message = ws.receive()
            if message.get("bytes") is not None:
                seqs.append(decode_frame(message["bytes"])[0]["seq"])
            elif json.loads(message["text"]).get("ended"):
                break
        assert seqs == sorted(seqs, reverse=True)
        assert seqs[-1] == ticks[0].seq


def test_a_replayed_field_by_element_is_the_one_the_loop_had(
    recorded: Recorded, review: TestClient
) -> None:
    name = recorded.path.name
    live = next(t for t in recorded.published[300:] if t.fields and t.fields.attack_goto)
    assert live.fields is not None
    rid, field = next(iter(live.fields.attack_goto.items()))
    got = review.get(
        f"/api/recordings/{name}/fields", params={"key": f"attack_goto/{rid}", "t_ns": live.t_ns}
    )
    assert got.status_code == 200, got.text
    body = got.json()
    assert body["seq"] == live.seq
    assert body["total"] == field.total.round(4).tolist()
    assert body["elements"] == {n: g.round(4).tolist() for n, g in field.elements}
    assert tuple(body["chosen"]) == field.chosen
    bad_key = review.get(f"/api/recordings/{name}/fields", params={"key": "nope", "t_ns": 0})
    assert bad_key.status_code == 422
    assert "expected" in bad_key.json()["detail"]
    unknown = review.get("/api/recordings/..%2Fx.mcap/fields", params={"key": "kick_to", "t_ns": 0})
    assert unknown.status_code == 404
    no_live = review.get("/api/recordings/live/fields", params={"key": "kick_to", "t_ns": 0})
    assert no_live.status_code == 404
    assert "review mode" in no_live.json()["detail"]

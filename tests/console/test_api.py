"""Every route of the console's API against the real app and loop (TestClient, lifespan on)."""

from __future__ import annotations

import json
import time

import pytest
from fastapi.testclient import TestClient

from server.console.app import create_app
from server.console.settings import ConsoleSettings
from server.maps.params import PARAM_SPECS
from tests.console.servers import TOKEN

CHANGING_ROUTES = [
    ("PUT", "/api/params", {"base_ramp_height": 41}),
    ("POST", "/api/params/reset", None),
    ("POST", "/api/match/start", None),
    ("POST", "/api/match/pause", None),
    ("POST", "/api/match/reset", None),
    ("POST", "/api/match/halt", None),
    ("PUT", "/api/match/settings", {"speed": 1.0}),
    ("POST", "/api/match/robots/1/failure", {"failed": True}),
]


def _values(client: TestClient) -> dict[str, float]:
    return {p["name"]: p["value"] for p in client.get("/api/params").json()["params"]}


@pytest.mark.faults
@pytest.mark.parametrize(("method", "path", "body"), CHANGING_ROUTES)
@pytest.mark.parametrize("header", [None, "Bearer wrong-token-xyz", "Basic dGVzdA=="])
def test_changing_the_match_needs_the_token(
    client: TestClient, method: str, path: str, body: object, header: str | None
) -> None:
    before = client.get("/api/match").json()
    params_before = _values(client)
    headers = {} if header is None else {"Authorization": header}
    response = client.request(method, path, json=body, headers=headers)
    assert response.status_code == 401
    assert response.headers["www-authenticate"] == "Bearer"
    assert "Bearer" in response.json()["detail"]
    after = client.get("/api/match").json()
    assert after["state"] == before["state"]
    assert after["sim"]["failed"] == before["sim"]["failed"]
    assert _values(client) == params_before


def test_viewing_needs_no_token(client: TestClient) -> None:
    deadline = time.monotonic() + 10
    while client.get("/api/health").json()["status"] != "ok" and time.monotonic() < deadline:
        time.sleep(0.05)
    health = client.get("/api/health").json()
    assert health["status"] == "ok" and health["source"] == "sim" and health["loop_alive"]
    assert health["league"] is None  # no league vision: no league counts
    first_seq = client.get("/api/state").json()["seq"]
    time.sleep(0.3)
    state = client.get("/api/state").json()
    assert state["seq"] > first_seq  # the loop is ticking
    assert client.get("/api/health").json()["loop_hz"] > 0
    assert {"world", "plan", "timings", "radio", "vision"} <= set(state)
    assert len(state["world"]["home"]) == 5 and state["plan"]["mode"] in ("attack", "defend")
    assert set(state["timings"]) >= {"capture", "vision", "plan", "radio", "publish"}
    assert all(t["p99_us"] >= t["p50_us"] >= 0 for t in state["timings"].values())
    params = client.get("/api/params").json()["params"]
    assert [p["name"] for p in params] == [s.name for s in PARAM_SPECS]
    first = params[0]
    assert set(first) == {"name", "group", "value", "default", "min", "max", "step", "unit", "help"}
    assert client.get("/api/match").status_code == 200
    assert client.get("/api/recordings").json()["recording"] is True


def test_a_valid_update_applies_and_reset_restores_defaults(
    client: TestClient, auth: dict[str, str]
) -> None:
    response = client.put(
        "/api/params", json={"base_ramp_height": 55, "mark_distance_m": 0.3}, headers=auth
    )
    assert response.status_code == 200
    values = {p["name"]: p["value"] for p in response.json()["params"]}
    assert values["base_ramp_height"] == 55.0 and values["mark_distance_m"] == 0.3
    assert _values(client)["base_ramp_height"] == 55.0
    events = client.get("/api/state").json()["events"]
    assert any(e["kind"] == "params" and "base_ramp_height" in e["detail"] for e in events)
    assert client.post("/api/params/reset", headers=auth).status_code == 200
    assert _values(client) == {s.name: s.default for s in PARAM_SPECS}


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ('{"base_ramp_height": 201}', "base_ramp_height"),  # above max
        ('{"mark_distance_m": -1}', "mark_distance_m"),  # below min
        ('{"base_ramp_height": false}', "base_ramp_height"),  # a bool is not a number
        ('{"base_ramp_height": "40"}', "base_ramp_height"),  # nor is a string
        ('{"base_ramp_height": null}', "base_ramp_height"),
        ('{"base_ramp_height": NaN}', "base_ramp_height"),
        ('{"base_ramp_height": 1e999}', "base_ramp_height"),
        ('{"no_such_weight": 1}', "no_such_weight"),  # unknown name
        ('{"base_ramp_height": 50, "kick_opponent_height": true}', "kick_opponent_height"),
        ('{"base_ramp_height": 50,', "body"),  # malformed JSON
        ("[1, 2]", "body"),
    ],
)
@pytest.mark.faults
def test_a_bad_update_is_refused_naming_the_field_and_changes_nothing(
    client: TestClient, auth: dict[str, str], body: str, field: str
) -> None:
    before = _values(client)
    response = client.put(
        "/api/params", content=body, headers={**auth, "Content-Type": "application/json"}
    )
    assert response.status_code == 422
    assert response.json()["message"].startswith(field)
    time.sleep(0.04)  # two ticks: a wrongly applied change would show by now
    assert _values(client) == before


@pytest.mark.parametrize("names", [2_000, 90_000])
def test_a_body_of_unknown_names_gets_a_short_422_naming_the_first_and_the_count(
    names: int,
) -> None:
    """Within the default body limit (2,000 names), and the 1 MiB of 90,000 names the probe sent
    with the limit raised to 2 MiB."""
    unknown = [f"no_such_weight_{i:06d}" for i in range(names)]
    body = json.dumps(dict.fromkeys(unknown, 1.0))
    settings = ConsoleSettings(
        token=TOKEN, record=None, viser_port=-1, max_body_bytes=max(64 * 1024, 2 * len(body))
    )
    auth = {"Authorization": f"Bearer {TOKEN}", "Content-Type": "application/json"}
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as client:
        before = _values(client)
        response = client.put("/api/params", content=body, headers=auth)
        assert response.status_code == 422
        assert len(response.content) < 2048  # five names and the count, not one error per name
        reply = response.json()
        assert reply["message"] == f"{unknown[0]}: unknown parameter ({names} unknown in all)"
        assert [entry["loc"] for entry in reply["detail"]] == [["body", n] for n in unknown[:5]]
        assert _values(client) == before


def test_match_control_round_trip(client: TestClient, auth: dict[str, str]) -> None:
    paused = client.post("/api/match/pause", headers=auth).json()
    assert paused["state"] == "paused" and paused["sim"]["paused"] is True
    clock = paused["sim"]["clock_s"]
    time.sleep(0.1)
    assert client.get("/api/match").json()["sim"]["clock_s"] == clock  # frozen
    running = client.post("/api/match/start", headers=auth).json()
    assert running["state"] == "running" and running["sim"]["paused"] is False
    halted = client.post("/api/match/halt", headers=auth).json()
    assert halted["state"] == "halted"
    time.sleep(0.05)
    state = client.get("/api/state").json()
    assert state["sent"] is False and state["state"] == "halted"
    assert client.post("/api/match/start", headers=auth).json()["state"] == "running"
    reset = client.post("/api/match/reset", json={"seed": 3}, headers=auth).json()
    assert reset["sim"]["clock_s"] < 0.5
    changed = client.put(
        "/api/match/settings",
        json={"speed": 2.0, "coordination": False, "opponents": "chaser"},
        headers=auth,
    ).json()
    assert changed["sim"]["speed"] == 2.0 and changed["sim"]["opponents"] == "chaser"
    assert changed["coordination"] is False
    failed = client.post("/api/match/robots/3/failure", json={"failed": True}, headers=auth)
    assert failed.json()["sim"]["failed"] == [3]
    repaired = client.post("/api/match/robots/3/failure", json={"failed": False}, headers=auth)
    assert repaired.json()["sim"]["failed"] == []
    back = client.put(
        "/api/match/settings",
        json={"speed": 1.0, "coordination": True, "opponents": "stationary"},
        headers=auth,
    ).json()
    assert back["coordination"] is True and back["sim"]["opponents"] == "stationary"


@pytest.mark.parametrize(
    ("method", "path", "body", "field"),
    [
        ("PUT", "/api/match/settings", {"speed": 0}, "speed"),
        ("PUT", "/api/match/settings", {"speed": "fast"}, "speed"),
        ("PUT", "/api/match/settings", {"opponents": "martians"}, "opponents"),
        ("PUT", "/api/match/settings", {"coordination": "on"}, "coordination"),
        ("PUT", "/api/match/settings", {"colour": "blue"}, "colour"),
        ("POST", "/api/match/reset", {"seed": -1}, "seed"),
        ("POST", "/api/match/robots/1/failure", {"failed": 1}, "failed"),
        ("POST", "/api/match/robots/300/failure", {"failed": True}, "robot_id"),
    ],
)
def test_bad_match_control_is_refused_naming_the_field(
    client: TestClient, auth: dict[str, str], method: str, path: str, body: object, field: str
) -> None:
    before = client.get("/api/match").json()
    response = client.request(method, path, json=body, headers=auth)
    assert response.status_code == 422
    assert field in response.json()["message"]
    after = client.get("/api/match").json()
    assert (after["state"], after["sim"]["speed"], after["sim"]["opponents"]) == (
        before["state"],
        before["sim"]["speed"],
        before["sim"]["opponents"],
    )


def test_a_robot_the_simulator_does_not_have_is_named(
    client: TestClient, auth: dict[str, str]
) -> None:
    response = client.post("/api/match/robots/9/failure", json={"failed": True}, headers=auth)
    assert response.status_code == 422
    assert "no robot 9" in response.json()["detail"]


def test_docs_and_page(client: TestClient) -> None:
    assert "swagger" in client.get("/docs").text.lower()
    spec = client.get("/openapi.json").json()
    assert spec["components"]["securitySchemes"]["HTTPBearer"]["scheme"] == "bearer"
    assert "ParamsUpdate" in spec["components"]["schemas"]
    page = client.get("/")
    assert page.status_code == 200 and 'data-testid="field-canvas"' in page.text
    assert client.get("/web/dashboard.css").status_code == 200
    assert client.get("/web/secrets.txt").status_code == 404


def test_a_reset_while_paused_shows_the_new_kick_off(
    client: TestClient, auth: dict[str, str]
) -> None:
    """Paused, the loop reads no camera; a reset still shows its kick-off, not the old match."""
    loop = client.app.state.console.loop  # type: ignore[attr-defined]

    def seen() -> dict[int, tuple[float, float]]:
        home = client.get("/api/state").json()["world"]["home"]
        return {r["id"]: (r["x"], r["y"]) for r in home}

    client.post("/api/match/start", headers=auth)
    time.sleep(1.5)  # the robots leave their kick-off places
    try:
        assert client.post("/api/match/pause", headers=auth).json()["state"] == "paused"
        time.sleep(0.2)
        before = seen()
        assert client.post("/api/match/reset", headers=auth).status_code == 200
        truth = {r.id: (r.x_m, r.y_m) for r in loop.sim.truth().home}
        moved = max(abs(before[i][0] - x) + abs(before[i][1] - y) for i, (x, y) in truth.items())
        assert moved > 0.05  # the kick-off differs from where the match had gone
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline:
            after = seen()
            off = max(abs(after[i][0] - x) + abs(after[i][1] - y) for i, (x, y) in truth.items())
            if off < 0.05:
                break
            time.sleep(0.05)
        assert off < 0.05, (after, truth)
        state = client.get("/api/state").json()
        assert state["state"] == "paused" and state["sent"] is False  # still nothing sent
        assert client.get("/api/match").json()["sim"]["paused"] is True
    finally:
        client.post("/api/match/start", headers=auth)

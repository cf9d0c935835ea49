"""``/api/tune`` on the real app: the token guards it, a bad search space is a 422 naming the
parameter, one tune at a time, and a stop ends the run at once."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from server.console.app import create_app
from server.console.settings import ConsoleSettings
from tests.console.servers import TOKEN

AUTH = {"Authorization": f"Bearer {TOKEN}"}
TINY = {"params": "clear_path_height", "budget": 50, "sessions_per_trial": 1, "minutes": 0.1}


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    folder: Path = tmp_path_factory.mktemp("tune-api")
    settings = ConsoleSettings(
        token=TOKEN, record=None, presets=folder / "presets", tuning=folder / "tuning"
    )
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as test_client:
        yield test_client


def test_starting_a_tune_needs_the_token(client: TestClient) -> None:
    assert client.post("/api/tune", json=TINY).status_code == 401
    assert client.get("/api/tune").json()["state"] == "idle"


@pytest.mark.parametrize(
    ("body", "needle"),
    [
        ({"params": "no_such_weight"}, "unknown parameter 'no_such_weight'"),
        ({"params": "clear_path_height=0:900"}, "outside the schema's"),
        ({"budget": 0}, "budget"),
        ({"preset": "../escape"}, "preset"),
    ],
)
def test_a_bad_tune_is_a_422_naming_the_problem(
    client: TestClient, body: dict[str, object], needle: str
) -> None:
    response = client.post("/api/tune", json=body, headers=AUTH)
    assert response.status_code == 422
    assert needle in response.text


def test_one_tune_at_a_time_and_stop_ends_it(client: TestClient) -> None:
    started = client.post("/api/tune", json=TINY, headers=AUTH)
    assert started.status_code == 202 and started.json()["state"] == "running"
    assert client.post("/api/tune", json=TINY, headers=AUTH).status_code == 409
    stopped = client.post("/api/tune/stop", headers=AUTH)
    assert stopped.status_code == 200
    deadline = time.monotonic() + 30  # the workers are killed; the run notices at once
    while (state := client.get("/api/tune").json()["state"]) == "running":
        assert time.monotonic() < deadline
        time.sleep(0.05)
    assert state == "stopped"


def test_a_finished_tunes_preset_is_listed_and_loads_into_the_loop(client: TestClient) -> None:
    body = {
        **TINY,
        "budget": 2,
        "minutes": 0.05,
        "opponents": ["chaser"],
        "holdout": 2,
        "top": 1,
        "workers": 1,
        "preset": "api-best",
    }
    assert client.post("/api/tune", json=body, headers=AUTH).status_code == 202
    deadline = time.monotonic() + 120
    while (status := client.get("/api/tune").json())["state"] == "running":
        assert time.monotonic() < deadline
        time.sleep(0.1)
    assert status["state"] == "done", status.get("error")
    assert status["preset"] == "api-best" and [t["trial"] for t in status["trials"]] == [0, 1]
    best = status["best"]
    assert best["vs_defaults"]["se"] >= 0 and isinstance(best["vs_defaults"]["beats"], bool)
    assert "api-best" in client.get("/api/presets").json()["presets"]
    assert client.post("/api/presets/api-best/load").status_code == 401  # the token guards it
    loaded = client.post("/api/presets/api-best/load", headers=AUTH)
    assert loaded.status_code == 200, loaded.text
    values = {p["name"]: p["value"] for p in loaded.json()["params"]}
    assert values["clear_path_height"] == best["params"]["clear_path_height"]

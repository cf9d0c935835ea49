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

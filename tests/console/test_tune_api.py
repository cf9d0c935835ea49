"""``/api/tune`` on the real app: the token guards it, a bad search space is a 422 naming the
parameter, one tune at a time, and a stop ends the run at once."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path
from typing import get_args

import pytest
from fastapi.testclient import TestClient

from server.console import schemas
from server.console.app import create_app
from server.console.settings import ConsoleSettings
from server.sim.profile import PROFILE_NAMES
from server.tune.objective import OBJECTIVES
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
        ({"profile": "rr99"}, "profile: Input should be 'modern' or 'rr98'"),
        ({"objective": "wins"}, "objective: Input should be"),
        ({"holdout": 1}, "holdout: Input should be greater than or equal to 2"),
        ({"top": 0}, "top: Input should be greater than or equal to 1"),
        ({"window": 0}, "window: Input should be greater than or equal to 1"),
        ({"held_out": 30}, "held_out: Extra inputs are not permitted"),
    ],
)
def test_a_bad_tune_is_a_422_naming_the_problem(
    client: TestClient, body: dict[str, object], needle: str
) -> None:
    response = client.post("/api/tune", json=body, headers=AUTH)
    assert response.status_code == 422
    answer = response.json()  # a schema error's first line, or the route's own detail
    assert needle in answer.get("message", answer["detail"])
    assert client.get("/api/tune").json()["state"] != "running"  # nothing was started


def test_the_bodys_choices_are_the_command_lines() -> None:
    assert set(get_args(schemas.TuneObjective)) == set(OBJECTIVES)
    assert get_args(schemas.TuneProfile) == PROFILE_NAMES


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
        "objective": "result",
        "profile": "rr98",
        "holdout": 3,
        "top": 2,
        "workers": 1,
        "preset": "api-best",
    }
    started = client.post("/api/tune", json=body, headers=AUTH)
    assert started.status_code == 202
    assert started.json()["objective"] == "result" and started.json()["profile"] == "rr98"
    deadline = time.monotonic() + 120
    phases = set()
    while (status := client.get("/api/tune").json())["state"] == "running":
        phases.add(status["phase"])
        assert time.monotonic() < deadline
        time.sleep(0.05)
    assert status["state"] == "done", status.get("error")
    assert phases <= {"search", "holdout"} and status["phase"] is None
    assert status["preset"] == "api-best" and [t["trial"] for t in status["trials"]] == [0, 1]
    # The held-out verdict, as the command line prints it: the same sessions for every arm.
    assert len(status["holdout_seeds"]) == 3
    defaults = status["defaults"]
    assert defaults["holdout_ci"]["sessions"] == 3
    assert defaults["holdout_ci"]["ci_low"] <= defaults["holdout_objective"]
    assert sorted(e["trial"] for e in status["holdout"]) == [0, 1]  # the top 2 of 2
    for entry in status["holdout"]:
        vs = entry["vs_defaults"]
        assert vs["sessions"] == 3 and vs["z"] > 1.96  # Bonferroni for the two re-scored
        assert vs["ci_low"] == pytest.approx(vs["diff"] - vs["z"] * vs["se"], abs=2e-4)
        assert vs["beats"] == (vs["ci_low"] > 0)
        assert entry["holdout_ci"]["mean"] == pytest.approx(entry["objective"], abs=1e-4)
        assert entry["holdout_ci"]["ci_low"] <= entry["objective"] <= entry["holdout_ci"]["ci_high"]
    best = status["best"]
    assert best["objective"] == max(e["objective"] for e in status["holdout"])
    assert best["vs_defaults"] == next(
        e["vs_defaults"] for e in status["holdout"] if e["trial"] == best["trial"]
    )
    assert "api-best" in client.get("/api/presets").json()["presets"]
    assert client.post("/api/presets/api-best/load").status_code == 401  # the token guards it
    loaded = client.post("/api/presets/api-best/load", headers=AUTH)
    assert loaded.status_code == 200, loaded.text
    values = {p["name"]: p["value"] for p in loaded.json()["params"]}
    assert values["clear_path_height"] == best["params"]["clear_path_height"]

"""A tuned preset A/B'd on a real recording: the what-if route re-plans with a saved preset's
weights (``?preset=``), and ``recordings whatif`` re-plans with two weight sets and counts where
their decisions differ."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from server.cli import main
from server.console.app import create_app
from server.console.presets import PresetStore
from server.console.settings import ConsoleSettings
from server.maps.params import DEFAULT_PARAMS
from server.recording.library import Library
from tests.console.servers import TOKEN
from tests.replay.conftest import Recorded

TUNED = {"kick_opponent_height": 300.0, "clear_path_height": 120.0}


@pytest.fixture(scope="module")
def presets(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("presets")
    PresetStore(folder).save("tuned", DEFAULT_PARAMS.updated(TUNED))
    return folder


@pytest.fixture
def review(recorded: Recorded, presets: Path) -> Iterator[TestClient]:
    settings = ConsoleSettings(token=TOKEN, viser_port=-1, presets=presets)
    app = create_app(settings, review=Library(recorded.path.parent))
    with TestClient(app, base_url="http://127.0.0.1") as client:
        yield client


def _post(review: TestClient, url: str, body: dict[str, Any]) -> dict[str, Any]:
    response = review.post(url, json=body)
    assert response.status_code == 200, response.text
    result: dict[str, Any] = response.json()
    return result


def test_the_route_replans_with_a_presets_weights(recorded: Recorded, review: TestClient) -> None:
    url = f"/api/recordings/{recorded.path.name}/whatif"
    by_preset = _post(review, f"{url}?preset=tuned", {})
    by_hand = _post(review, url, {"params": DEFAULT_PARAMS.updated(TUNED).as_dict()})

    def decisions(result: dict[str, Any]) -> list[tuple[int, list[int]]]:
        return [(f["t_ns"], f["changed_robots"]) for f in result["frames"]]

    assert decisions(by_preset) == decisions(by_hand)  # (the plans' own timings differ)
    assert by_preset["per_robot"] == by_hand["per_robot"]
    assert by_preset["frames_changed"] > 0


def test_the_route_names_a_missing_preset(recorded: Recorded, review: TestClient) -> None:
    response = review.post(f"/api/recordings/{recorded.path.name}/whatif?preset=nope", json={})
    assert response.status_code == 404 and "no preset named 'nope'" in response.text


def _cli(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = main(["recordings", "whatif", *args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_the_ab_of_a_tuned_preset_against_the_defaults(
    recorded: Recorded, review: TestClient, presets: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rec, folder = str(recorded.path), str(presets)
    code, out, _ = _cli(capsys, rec, "--preset", "tuned", "--presets", folder, "--json")
    assert code == 0
    ab = json.loads(out)
    assert (ab["a"], ab["b"]) == ("defaults", "tuned")
    assert 0 < ab["frames_differ"] <= ab["frames_planned"]
    assert ab["differ_fraction"] == ab["frames_differ"] / ab["frames_planned"]
    assert any(robot["differ"] > 0 for robot in ab["per_robot"].values())
    frame = ab["frames"][0]
    assert frame["a"] != frame["b"] and frame["differ_robots"]

    # A preset against itself differs nowhere; the recorded weights depart from nothing.
    code, out, _ = _cli(
        capsys, rec, "--preset", "tuned", "--against", "recorded", "--presets", folder, "--json"
    )
    against_recorded = json.loads(out)
    assert against_recorded["a_departs_fraction"] == 0.0
    route = _post(review, f"/api/recordings/{recorded.path.name}/whatif?preset=tuned", {})
    assert against_recorded["b_departs_fraction"] == route["changed_fraction"]
    assert against_recorded["frames_planned"] == route["frames_planned"] == ab["frames_planned"]
    code, out, _ = _cli(
        capsys, rec, "--preset", "tuned", "--against", "tuned", "--presets", folder, "--json"
    )
    assert json.loads(out)["frames_differ"] == 0

    code, out, _ = _cli(capsys, rec, "--preset", "tuned", "--presets", folder)
    assert code == 0 and "tuned (B) against defaults (A)" in out and "differ in" in out


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--preset", "nope"], "no preset named 'nope'"),
        (["--preset", "tuned", "--against", "../x"], "preset name '../x'"),
    ],
)
def test_a_bad_ab_is_exit_2_and_one_line(
    recorded: Recorded,
    presets: Path,
    args: list[str],
    needle: str,
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, out, err = _cli(capsys, str(recorded.path), *args, "--presets", str(presets))
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], err


def test_an_ab_of_a_missing_recording_is_exit_2(
    presets: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = _cli(
        capsys, str(tmp_path / "none.mcap"), "--preset", "tuned", "--presets", str(presets)
    )
    assert code == 2 and "no such recording" in err

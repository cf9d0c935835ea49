"""``tune --profile rr98``: every session is played with the paper's robots, and the preset says
which profile it was tuned on."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from server.cli import main
from server.console.presets import PresetStore
from server.maps.params import DEFAULT_PARAMS
from server.sim.profile import PROFILES
from server.sim.session import SessionConfig, run_session

pytestmark = pytest.mark.slow

MINUTES = 10 / 60
"""Ten seconds: in five (seed 3000) rr98 and modern happened to give the same session."""


def test_a_tune_in_rr98_plays_rr98_sessions_and_its_preset_records_the_profile(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run.jsonl"
    args = [
        *("tune", "--profile", "rr98", "--params", "clear_path_height", "--budget", "2"),
        *("--sessions-per-trial", "1", "--minutes", str(MINUTES), "--opponents", "chaser"),
        *("--holdout", "2", "--top", "1", "--workers", "2", "--seed", "3"),
        *("--out", str(out), "--presets", str(tmp_path / "presets"), "--preset", "paper"),
        "--json",
    ]
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["config"]["profile"] == "rr98"
    results = [json.loads(line) for line in out.read_text().splitlines()[1:]]
    trial = next(r for r in results if r["key"] == "trial-0")
    (played,) = trial["sessions"]

    def session(profile: str) -> dict[str, object]:
        config = SessionConfig(
            opponents="chaser",
            minutes=MINUTES,
            seed=played["seed"],
            params=DEFAULT_PARAMS.updated(trial["params"]),
            profile=PROFILES[profile],
        )
        return {"opponents": "chaser", **run_session(config)}

    # The trial is exactly the rr98 session with its weights, and not the modern one.
    assert played == session("rr98")
    assert played != session("modern")

    store = PresetStore(tmp_path / "presets")
    body = json.loads((tmp_path / "presets" / "paper.json").read_text())
    assert body["tuned"]["profile"] == "rr98"
    assert body["tuned"]["vs_defaults"] == summary["best"]["vs_defaults"]
    assert (
        store.load("paper").as_dict()["clear_path_height"]
        == (summary["best"]["params"]["clear_path_height"])
    )

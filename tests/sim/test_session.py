"""Sessions: deterministic per seed, the same through a process pool; `match` CLI contract;
and the end-to-end: MAPS against the blocks for 60 simulated seconds scores."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from server.sim.session import SessionConfig, run_session


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "server", "match", *args],
        capture_output=True,
        text=True,
        timeout=240,
        check=False,
    )


def test_same_seed_same_session_and_another_seed_another() -> None:
    config = SessionConfig(coordination=False, minutes=0.25, seed=5)
    first = run_session(config)
    assert run_session(config) == first
    other = run_session(SessionConfig(coordination=False, minutes=0.25, seed=6))
    assert other["seed"] == 6
    assert {k: v for k, v in other.items() if k != "seed"} != {
        k: v for k, v in first.items() if k != "seed"
    }


def test_match_cli_json_through_a_pool_equals_in_process_runs() -> None:
    done = _cli(
        "--coordination",
        "off",
        "--sessions",
        "2",
        "--minutes",
        "0.2",
        "--seed",
        "3",
        "--workers",
        "2",
        "--json",
    )
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""  # no progress bar when stderr is not a terminal
    out = json.loads(done.stdout)
    assert [s["seed"] for s in out["sessions"]] == [3, 4]
    for session in out["sessions"]:
        expected = run_session(SessionConfig(coordination=False, minutes=0.2, seed=session["seed"]))
        assert session == expected
    assert out["mean"]["goals_for"] == pytest.approx(
        sum(s["goals_for"] for s in out["sessions"]) / 2
    )
    assert out["config"]["coordination"] == "off"
    assert out["config"]["opponents"] == "stationary"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("--sessions", "0"), "--sessions"),
        (("--minutes", "-1"), "--minutes"),
        (("--minutes", "nan"), "--minutes"),
        (("--opponents", "wood"), "--opponents"),
        (("--vision-latency-ms", "5000"), "latency"),
        (("--profile", "rr98", "--vision-fps", "0"), "vision_fps"),
        (("--profile", "rr97"), "--profile"),
    ],
)
def test_match_cli_bad_input_is_one_clear_line(args: tuple[str, ...], needle: str) -> None:
    done = _cli(*args)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0]
    assert "Traceback" not in done.stderr


def test_match_cli_profile_sets_the_robots_vision_and_radio() -> None:
    done = _cli("--profile", "rr98", "--vision-fps", "6", "--minutes", "0.1", "--json")
    assert done.returncode == 0, done.stderr
    config = json.loads(done.stdout)["config"]
    assert config["profile"] == "rr98"
    assert config["vision"]["fps"] == 6.0
    assert config["radio"]["baud"] == 9600


@pytest.mark.slow
def test_maps_on_against_the_blocks_scores_within_60_s() -> None:
    result = run_session(SessionConfig(coordination=True, opponents="stationary", minutes=1.0))
    assert result["goals_for"] >= 1

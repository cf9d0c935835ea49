"""The search space, the objective's noise test and the journal, on their own."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from server.cli import main
from server.maps.params import PARAM_SPECS, Params
from server.tune.journal import Journal, JournalError
from server.tune.objective import margin, mean_ci, paired, score
from server.tune.report import verdict_words
from server.tune.space import SpaceError, parse_space


def test_space_reads_the_schema_and_keeps_every_value_on_its_step_grid() -> None:
    (dim,) = parse_space("attack_robot_radius_m=0.05:0.5")
    assert (dim.low, dim.step) == (0.05, 0.01) and dim.high == pytest.approx(0.5)
    # Every parameter of the schema is tunable over its full range, including new ones.
    dims = parse_space(",".join(spec.name for spec in PARAM_SPECS))
    for dim, spec in zip(dims, PARAM_SPECS, strict=True):
        assert spec.min == dim.low < dim.high <= spec.max
        Params(**{dim.name: dim.high})  # the top of the grid is a valid value


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("no_such_weight", "unknown parameter 'no_such_weight'"),
        ("kick_opponent_height=-5:100", "outside the schema's [0, 300]"),
        ("kick_opponent_height=50:20", "must be below"),
        ("kick_opponent_height=1", "bounds must be lo:hi"),
        ("kick_opponent_height,kick_opponent_height", "named twice"),
    ],
)
def test_bad_spaces_name_the_parameter(text: str, needle: str) -> None:
    with pytest.raises(SpaceError, match=needle.replace("[", r"\[")):
        parse_space(text)


def _session(opponents: str, seed: int, gf: int, ga: int, locks: int = 0) -> dict[str, object]:
    return {
        "opponents": opponents,
        "seed": seed,
        "goals_for": gf,
        "goals_against": ga,
        "locked_robots": locks,
        "free_balls": 0,
    }


def test_goal_difference_per_5_minutes_with_locks_breaking_ties() -> None:
    one_minute = [_session("stationary", 0, 2, 0), _session("chaser", 0, 0, 1, locks=1)]
    # (2 - 0) * 5 and (0 - 1) * 5 per 5 minutes, less a hundredth per lock per 5 minutes.
    assert score("goal-diff", one_minute, 1.0) == pytest.approx((10 - 5 - 0.05) / 2)


def test_a_steady_gain_beats_the_noise_and_a_coin_flip_does_not() -> None:
    base = [_session("chaser", s, 1, 1) for s in range(6)]
    better = [_session("chaser", s, 2, 1) for s in range(6)]
    noisy = [_session("chaser", s, 2 if s % 2 else 0, 1) for s in range(6)]
    assert paired("goal-diff", better, base, 1.0)["beats"] is True
    assert paired("goal-diff", noisy, base, 1.0)["beats"] is False


def test_a_trial_the_defaults_beat_for_sure_is_called_worse_not_within_the_noise() -> None:
    base = [_session("chaser", s, 2, 1) for s in range(6)]
    worse = [_session("chaser", s, 1, 1) for s in range(6)]
    noisy = [_session("chaser", s, 3 if s % 2 else 1, 1) for s in range(6)]
    assert verdict_words(paired("goal-diff", worse, base, 1.0)) == (
        "worse than the defaults beyond the noise"
    )
    assert verdict_words(paired("goal-diff", noisy, base, 1.0)) == "within the noise"
    assert verdict_words(paired("goal-diff", base, worse, 1.0)) == (
        "beats the defaults beyond the noise"
    )


def test_the_result_counts_a_run_of_kick_off_goals_as_one_win() -> None:
    run = [_session("stationary", 0, 20, 0), _session("chaser", 0, 0, 1)]
    steady = [_session("stationary", 0, 1, 0), _session("chaser", 0, 0, 1)]
    assert score("result", run, 1.0) == score("result", steady, 1.0) == 0.0
    assert score("goal-diff", run, 1.0) > 10 * score("goal-diff", steady, 1.0)


def test_the_verdict_is_an_interval_and_picking_the_best_of_three_widens_it() -> None:
    base = [_session("chaser", s, 1, 1) for s in range(8)]
    # Better by a goal in five sessions of eight: a mean of 0.625 goals, 3.125 per 5 minutes.
    better = [_session("chaser", s, 2 if s < 5 else 1, 1) for s in range(8)]
    one = paired("goal-diff", better, base, 1.0, margin(1))
    assert one["diff"] == pytest.approx(3.125) and one["sessions"] == 8
    assert one["ci_low"] == pytest.approx(3.125 - margin(1) * one["se"], abs=1e-3)
    assert margin(1) == pytest.approx(1.96, abs=0.01)
    assert margin(3) > margin(1)
    assert one["beats"] is True and one["ci_low"] > 0
    # Each side's own held-out score: the mean and its interval.
    ci = mean_ci("goal-diff", better, 1.0)
    assert ci["mean"] == pytest.approx(3.125)  # its own goal difference, base scoring 0
    assert ci["ci_low"] < ci["mean"] < ci["ci_high"]


def test_journal_drops_a_line_cut_short_and_refuses_another_run(tmp_path: Path) -> None:
    path = tmp_path / "run.jsonl"
    journal = Journal(path, {"seed": 1})
    journal.add_result({"key": "trial-0", "objective": 1.0})
    journal.close()
    with path.open("a") as handle:
        handle.write('{"kind": "result", "key": "trial-1", "obj')  # killed mid-write
    again = Journal(path, {"seed": 1})
    assert list(again.results) == ["trial-0"]
    again.add_result({"key": "trial-1", "objective": 2.0})
    again.close()
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    assert [line.get("key") for line in lines] == [None, "trial-0", "trial-1"]
    with pytest.raises(JournalError, match="seed differ"):
        Journal(path, {"seed": 2})


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--params", "no_such_weight"], "unknown parameter 'no_such_weight'"),
        (["--params", "clear_path_height=0:900"], "clear_path_height: bounds 0:900 are outside"),
        (["--budget", "0"], "--budget must be in [1, 10000], got 0"),
        (["--ray", "127.0.0.1:1"], "cannot reach Ray at 127.0.0.1:1"),
        (["--opponents", "robots"], "unknown opposition 'robots'"),
        (["--profile", "rr99"], "--profile: invalid choice: 'rr99'"),
    ],
)
def test_bad_input_is_exit_2_and_one_line(
    args: list[str], needle: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = ["--out", str(tmp_path / "run.jsonl"), "--presets", str(tmp_path / "presets")]
    assert main(["tune", *args, *out]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], captured.err
    assert captured.out == ""

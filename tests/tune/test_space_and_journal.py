"""The search space, the objective's noise test and the journal, on their own."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from server.cli import main
from server.maps.params import PARAM_SPECS, Params
from server.tune.journal import Journal, JournalError
from server.tune.objective import paired, score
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

"""``maps-console plan`` as a user runs it: a real process, real files, real exit codes."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

WORLD = {
    "field": {"length_m": 2.74, "width_m": 1.525, "goal_width_m": 0.5},
    "ball": {"x": 0.10, "y": -0.20},
    "home": [
        {"id": 0, "x": -1.25, "y": 0.0, "theta": 0.0, "role": "goalie"},
        {"id": 1, "x": -0.60, "y": 0.30, "theta": 0.0, "role": "defender"},
        {"id": 2, "x": 0.05, "y": -0.15, "theta": 0.0, "role": "centre"},
        {"id": 3, "x": 0.20, "y": 0.40, "theta": 0.0, "role": "left_wing"},
        {"id": 4, "x": 0.20, "y": -0.50, "theta": 0.0, "role": "right_wing"},
    ],
    "opponents": [{"x": 0.50, "y": 0.30}, {"x": 0.9, "y": -0.1}],
    "params": {},
}


def _run(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "server", *args],
        input=stdin,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def test_plan_prints_the_design_plan_object(tmp_path):
    path = tmp_path / "world.json"
    path.write_text(json.dumps(WORLD))
    result = _run("plan", "--world", str(path))
    assert result.returncode == 0, result.stderr
    plan = json.loads(result.stdout)
    assert set(plan) == {"mode", "kicker", "robots", "elapsed_us"}
    assert plan["mode"] == "attack" and plan["kicker"] == 2
    assert [r["id"] for r in plan["robots"]] == [0, 1, 2, 3, 4]
    for robot in plan["robots"]:
        assert robot["command"] in {"goto", "kick", "halt"}
        assert set(robot["target"]) == {"x", "y"}
    kicker = next(r for r in plan["robots"] if r["id"] == 2)
    assert kicker["command"] == "kick" and kicker["target"]["x"] > 0.1
    # Parameters in the snapshot apply: a much steeper dish keeps the kick short.
    steep = dict(WORLD, params={"kick_dish_per_m2": 100.0})
    path.write_text(json.dumps(steep))
    short = json.loads(_run("plan", "--world", str(path)).stdout)
    short_kick = next(r for r in short["robots"] if r["id"] == 2)["target"]
    assert abs(short_kick["x"] - 0.1) < abs(kicker["target"]["x"] - 0.1)


def _broken(**changes: object) -> str:
    world = json.loads(json.dumps(WORLD))
    for key, value in changes.items():
        if value is None and key in world:
            del world[key]
        else:
            world[key] = value
    return json.dumps(world)


@pytest.mark.parametrize(
    ("stdin", "message"),
    [
        ('{"ball": ', "malformed JSON"),
        (_broken(ball={"x": float("nan"), "y": 0.0}), "NaN"),
        (
            _broken(home=[{"id": 1, "x": 2.0, "y": 0.0, "theta": 0.0, "role": "centre"}]),
            "home[0]: (2.0, 0.0) is outside the field",
        ),
        (
            _broken(home=[{"id": 1, "x": 0.0, "y": 0.0, "theta": 0.0, "role": "striker"}]),
            "home[0].role: unknown role",
        ),
        (_broken(opponents=None), "missing 'opponents'"),
        (_broken(home=None), "missing 'home'"),
        (_broken(params={"clear_path_height": False}), "params.clear_path_height"),
        (_broken(params={"clear_path_height": 1e6}), "outside"),
        (_broken(ball={"x": "0", "y": 0}), "ball.x: expected a number"),
        ("[1, 2]", "world: expected an object"),
    ],
)
def test_bad_worlds_give_one_clear_line_and_a_non_zero_exit(stdin, message):
    result = _run("plan", "--world", "-", stdin=stdin)
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr
    assert message in lines[0]


def test_missing_file_and_missing_argument_are_reported_not_raised(tmp_path):
    for args in (("plan", "--world", str(tmp_path / "nope.json")), ("plan",), ("nosuch",)):
        result = _run(*args)
        assert result.returncode == 2 and "Traceback" not in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1


def test_plan_worlds_prints_one_plan_a_line_with_the_memory_carried(tmp_path):
    # The same world for 4 s: the defender never reaches its target. Planned alone, each line
    # would say "ok"; carried from line to line, the monitor finds it stalled, then failed.
    lines = [json.dumps(dict(WORLD, t_ns=k * 250_000_000)) for k in range(17)]
    path = tmp_path / "worlds.jsonl"
    path.write_text("\n".join(lines) + "\n")
    result = _run("plan", "--worlds", str(path))
    assert result.returncode == 0, result.stderr
    plans = [json.loads(line) for line in result.stdout.splitlines()]
    assert [p["t_ns"] for p in plans] == [k * 250_000_000 for k in range(17)]
    health = [next(r for r in p["robots"] if r["id"] == 1)["health"] for p in plans]
    assert health[0] == "ok" and "suspect" in health and health[-1] == "failed"
    alone = _run("plan", "--world", "-", stdin=lines[-1])
    assert next(r for r in json.loads(alone.stdout)["robots"] if r["id"] == 1)["health"] == "ok"


@pytest.mark.parametrize(
    ("lines", "message"),
    [
        ([json.dumps(WORLD)], "line 1: missing 't_ns'"),
        ([json.dumps(dict(WORLD, t_ns=5)), "{"], "line 2: malformed JSON"),
        ([json.dumps(dict(WORLD, t_ns=5)), json.dumps(dict(WORLD, t_ns=1))], "goes back in time"),
    ],
)
def test_bad_sequences_name_the_line(tmp_path, lines, message):
    path = tmp_path / "worlds.jsonl"
    path.write_text("\n".join(lines))
    result = _run("plan", "--worlds", str(path))
    assert result.returncode == 2 and result.stdout == ""
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1

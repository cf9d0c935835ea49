"""Tiny real tunes: the same best trial on the local pool and on Ray, a killed worker's trial
run again, a failing trial recorded while the search goes on, an interrupted run resumed."""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from server.tune.backends import LocalPool, RayPool
from server.tune.jobs import Job, run_job
from server.tune.journal import Journal
from server.tune.search import TuneConfig, Tuner
from tests.tune.configs import MINUTES, SPACE, TINY, tinier

pytestmark = pytest.mark.slow

CLI_TINY = [
    *("--params", SPACE, "--budget", "4", "--sessions-per-trial", "1"),
    *("--minutes", str(MINUTES), "--holdout", "2", "--top", "2", "--window", "4"),
    *("--workers", "2", "--json"),
]


def _path(summary: dict[str, Any]) -> list[tuple[int, dict[str, float], float | None]]:
    """What the search did: each trial's number, parameters and objective."""
    return [(t["trial"], t["params"], t["objective"]) for t in summary["trials"]]


def _tune(config: TuneConfig, backend: Any, path: Path) -> dict[str, Any]:
    journal = Journal(path, config.describe())
    try:
        return Tuner(config, backend, journal).run()
    finally:
        backend.close()
        journal.close()


def _no_loss(*args: object) -> None:
    raise AssertionError(f"no worker should die here: {args}")


@pytest.fixture(scope="module")
def local_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    path = tmp_path_factory.mktemp("local") / "run.jsonl"
    return _tune(TINY, LocalPool(2, _no_loss), path)


def test_local_pool_and_ray_give_the_same_best_trial(
    local_run: dict[str, Any], tmp_path: Path
) -> None:
    import ray  # the optional extra; make test installs it, so this test always runs

    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ray.init(
        num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING
    )
    try:
        ray_run = _tune(TINY, RayPool("local", 2, _no_loss), tmp_path / "run.jsonl")
    finally:
        ray.shutdown()
    assert ray_run["best"] is not None
    assert ray_run["best"]["trial"] == local_run["best"]["trial"]
    assert ray_run["best"]["params"] == local_run["best"]["params"]
    assert _path(ray_run) == _path(local_run)
    assert ray_run["holdout"] == local_run["holdout"]
    # The search explored: four distinct parameter sets, each scored.
    assert len({json.dumps(p) for _, p, _ in _path(local_run)}) == 4
    assert all(objective is not None for _, _, objective in _path(local_run))


def fail_trial_1(job: Job) -> dict[str, Any]:
    """A worker function whose trial 1 raises, as a planner bug would."""
    if job.key == "trial-1":
        raise ZeroDivisionError("the planner divided by zero")
    return run_job(job)


def test_a_trial_that_raises_is_recorded_failed_and_the_search_goes_on(tmp_path: Path) -> None:
    config = tinier()
    summary = _tune(config, LocalPool(2, _no_loss, fn=fail_trial_1), tmp_path / "run.jsonl")
    failed = summary["trials"][1]
    assert failed["state"] == "failed" and "ZeroDivisionError" in failed["error"]
    assert [t["state"] for t in summary["trials"]] == ["complete", "failed", "complete"]
    assert summary["best"] is not None and summary["best"]["trial"] != 1


def _cli(out: Path, *extra: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "server", "tune", *CLI_TINY, "--out", str(out), *extra],
        cwd=out.parent,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _records(path: Path) -> list[dict[str, Any]]:
    if not path.exists():
        return []
    lines = path.read_text().split("\n")[:-1]  # the last line may be half written
    return [json.loads(line) for line in lines]


def _trials_done(path: Path) -> list[str]:
    return [r["key"] for r in _records(path) if r.get("key", "").startswith("trial-")]


def _wait_for(condition: Any, proc: subprocess.Popen[str], timeout_s: float = 120) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


def _children(pid: int) -> list[tuple[int, str]]:
    """(pid, command line) of the processes whose parent is ``pid``."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if int(stat.rpartition(")")[2].split()[1]) == pid:
            out.append((int(entry.name), cmdline))
    return out


def _workers(pid: int) -> list[int]:
    return [child for child, cmd in _children(pid) if "spawn_main" in cmd]


def test_a_killed_workers_trial_is_run_again(tmp_path: Path) -> None:
    out = tmp_path / "run.jsonl"
    proc = _cli(out)
    _wait_for(lambda: len(_trials_done(out)) >= 1 and len(_workers(proc.pid)) == 2, proc)
    os.kill(_workers(proc.pid)[0], signal.SIGKILL)
    stdout, stderr = proc.communicate(timeout=180)
    assert proc.returncode == 0, stderr
    summary = json.loads(stdout)
    lost = [e for e in summary["events"] if e["event"] == "worker_lost"]
    assert len(lost) == 1, summary["events"]
    records = [r for r in _records(out) if r.get("kind") == "result"]
    # Every job finished once; the lost one on its second attempt, with a result.
    assert sorted(r["key"] for r in records) == sorted({r["key"] for r in records})
    again = next(r for r in records if r["key"] == lost[0]["key"])
    assert again["attempts"] == 2 and again["state"] == "complete"
    assert [t["state"] for t in summary["trials"]] == ["complete"] * 4


def test_an_interrupted_run_resumes_and_repeats_no_finished_trial(
    local_run: dict[str, Any], tmp_path: Path
) -> None:
    out = tmp_path / "run.jsonl"
    proc = _cli(out)
    _wait_for(lambda: len(_trials_done(out)) >= 2, proc)
    proc.send_signal(signal.SIGTERM)  # as a process manager stops it
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "interrupted" in stderr
    assert _workers(proc.pid) == []  # no worker left behind
    before = _trials_done(out)
    assert len(before) >= 2

    proc = _cli(out)
    stdout, stderr = proc.communicate(timeout=180)
    assert proc.returncode == 0, stderr
    summary = json.loads(stdout)
    after = _trials_done(out)
    assert after[: len(before)] == before
    assert sorted(after) == [f"trial-{n}" for n in range(4)]  # each trial played once
    assert summary["resumed_trials"] == len(before)
    # And the resumed search is the one an uninterrupted run makes.
    assert _path(summary) == _path(local_run)
    assert summary["best"]["trial"] == local_run["best"]["trial"]
    assert Path(summary["preset"]).is_file() and Path(summary["plot"]).stat().st_size > 0

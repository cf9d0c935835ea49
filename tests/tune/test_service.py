"""A tune run by the console's service: trials readable while they come, the preset saved."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from server.console.presets import PresetStore
from server.tune.search import TuneConfig
from server.tune.service import TuneBusyError, TuneService
from server.tune.space import parse_space

pytestmark = pytest.mark.slow


def test_a_console_tune_fills_its_table_and_saves_a_preset_the_dashboard_lists(
    tmp_path: Path,
) -> None:
    store = PresetStore(tmp_path / "presets")
    service = TuneService(store, tmp_path / "tuning")
    config = TuneConfig(
        dims=parse_space("clear_path_height"),
        budget=3,
        sessions_per_trial=1,
        minutes=5 / 60,
        opponents=("chaser",),
        holdout=2,
        top=1,
        window=2,
    )
    first = service.start(config, 1, "from-console")
    assert first["state"] == "running" and first["trials"] == []
    with pytest.raises(TuneBusyError):
        service.start(config, 1, "another")
    seen = []
    deadline = time.monotonic() + 120
    while (status := service.status())["state"] == "running":
        seen.append(len(status["trials"]))
        assert time.monotonic() < deadline
        time.sleep(0.05)
    assert status["state"] == "done", status.get("error")
    assert [t["trial"] for t in status["trials"]] == [0, 1, 2]
    assert any(0 < n < 3 for n in seen)  # the table filled in trial by trial
    assert status["preset"] == "from-console" and "from-console" in store.names()
    best = status["best"]
    assert store.load("from-console").as_dict()["clear_path_height"] == best["params"][
        "clear_path_height"
    ]

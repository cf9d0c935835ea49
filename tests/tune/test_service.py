"""A tune run by the console's service: trials readable while they come, the preset saved."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from server.console.presets import PresetStore
from server.tune.service import TuneBusyError, TuneService
from server.tune.space import parse_space
from tests.tune.configs import tinier

pytestmark = pytest.mark.slow


def test_a_console_tune_fills_its_table_and_saves_a_preset_the_dashboard_lists(
    tmp_path: Path,
) -> None:
    store = PresetStore(tmp_path / "presets")
    service = TuneService(store, tmp_path / "tuning")
    config = tinier(dims=parse_space("clear_path_height"), window=2)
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
    assert (
        store.load("from-console").as_dict()["clear_path_height"]
        == best["params"]["clear_path_height"]
    )


def test_closing_the_console_ends_a_running_tune_and_its_workers(tmp_path: Path) -> None:
    service = TuneService(PresetStore(tmp_path / "presets"), tmp_path / "tuning")
    service.start(tinier(budget=50), 1, "closed")
    deadline = time.monotonic() + 120
    while not service.status()["trials"]:
        assert time.monotonic() < deadline and service.status()["state"] == "running"
        time.sleep(0.05)
    service.close()
    status = service.status()
    assert status["state"] == "stopped" and len(status["trials"]) < 50
    assert "closed" not in PresetStore(tmp_path / "presets").names()

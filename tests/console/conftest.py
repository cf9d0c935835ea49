"""Fixtures for the console's tests: one app with a running loop per module."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from server.console.app import create_app
from server.console.clock import ManualClock
from server.console.loop import MatchLoop
from server.console.settings import ConsoleSettings
from server.console.sim_source import SimSource, sim_radio
from server.console.ticks import Tick
from tests.console.servers import TOKEN


@pytest.fixture(scope="module")
def recordings(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("recordings")


@pytest.fixture(scope="module")
def client(recordings: Path) -> Iterator[TestClient]:
    """The real app (simulator source, sim radio, recording on) with its lifespan running."""
    settings = ConsoleSettings(
        token=TOKEN,
        record=recordings,
        presets=recordings / "presets",
        calibrations=recordings / "calibrations",
    )
    app = create_app(settings)
    with TestClient(app, base_url="http://127.0.0.1") as test_client:
        yield test_client


@pytest.fixture
def auth() -> dict[str, str]:
    return {"Authorization": f"Bearer {TOKEN}"}


class _Wanting:
    def publish(self, tick: Tick) -> None:
        return None

    def wanted_fields(self) -> bool:
        return True  # every working field


@pytest.fixture(scope="module")
def ticks() -> list[Tick]:
    """A second of the simulated match's ticks, with every working field inspected."""
    sim = SimSource()
    clock = ManualClock()
    loop = MatchLoop(
        sim, sim.calibration(), sim_radio(sim), sim=sim, clock=clock, publisher=_Wanting()
    )
    out = []
    for _ in range(60):
        out.append(loop.tick())
        clock.advance(loop.period_ns)
    return out

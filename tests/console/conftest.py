"""Fixtures for the console's tests: one app with a running loop per module."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from server.console.app import create_app
from server.console.settings import ConsoleSettings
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

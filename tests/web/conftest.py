"""Fixtures for the dashboard's browser tests: a real console (uvicorn on an ephemeral port of
127.0.0.1, the simulator, the viser view) and Debian's Chromium driven by Playwright."""

from __future__ import annotations

import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

import httpx
import pytest
from playwright.sync_api import BrowserContext, ConsoleMessage, Page, Playwright, sync_playwright

from server.console.app import create_app
from server.console.runtime import Console
from server.console.settings import ConsoleSettings
from tests.console.servers import TOKEN, ServerThread

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
ARTIFACTS = Path(__file__).resolve().parents[1] / "artifacts"


class Dashboard:
    """The running console: its URL, its in-process state, and a REST client with the token."""

    def __init__(self, server: ServerThread) -> None:
        self.server = server
        self.url = server.base_url
        self.http = httpx.Client(base_url=self.url, headers={"Authorization": f"Bearer {TOKEN}"})

    @property
    def console(self) -> Console:
        console: Console | None = self.server.server.config.app.state.console  # type: ignore[union-attr]
        assert console is not None
        return console

    @property
    def viser_url(self) -> str:
        viser = self.server.server.config.app.state.viser  # type: ignore[union-attr]
        assert viser is not None
        return str(viser.url)


@pytest.fixture(scope="session")
def dashboard(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Dashboard]:
    presets = tmp_path_factory.mktemp("presets")
    calibrations = tmp_path_factory.mktemp("calibrations")
    settings = ConsoleSettings(
        token=TOKEN,
        record=None,
        presets=presets,
        calibrations=calibrations,
        tuning=tmp_path_factory.mktemp("tuning"),
        viser_port=0,
    )
    with ServerThread(create_app(settings)) as server:
        board = Dashboard(server)
        yield board
        board.http.close()


@pytest.fixture(scope="session")
def playwright() -> Iterator[Playwright]:
    with sync_playwright() as p:
        yield p


@pytest.fixture(scope="session")
def browser(playwright: Playwright) -> Iterator[BrowserContext]:
    with tempfile.TemporaryDirectory(prefix="maps-chromium-") as profile:
        context = playwright.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM,
            args=CHROMIUM_ARGS,
            headless=True,
            viewport={"width": 1600, "height": 1000},
        )
        yield context
        context.close()


Opener = Callable[[str], tuple[Page, list[str]]]


class PageErrors:
    def __init__(self) -> None:
        self.errors: list[str] = []

    def console(self, message: ConsoleMessage) -> None:
        if message.type == "error":
            self.errors.append(f"console: {message.text}")


@pytest.fixture
def open_page(browser: BrowserContext) -> Iterator[Opener]:
    """``open_page(url) -> (page, errors)``; every page it opened is closed afterwards."""
    pages: list[Page] = []

    def opener(url: str) -> tuple[Page, list[str]]:
        page = browser.new_page()
        pages.append(page)
        seen = PageErrors()
        page.on("console", seen.console)
        page.on("pageerror", lambda error: seen.errors.append(f"page error: {error}"))
        page.goto(url)
        return page, seen.errors

    yield opener
    for page in pages:
        page.close()


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS

"""Fixtures for the dashboard's browser tests: a real console (uvicorn on an ephemeral port of
127.0.0.1, the simulator, the viser view) and Debian's Chromium driven by Playwright."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import httpx
import pytest
from playwright.sync_api import (
    Browser,
    BrowserContext,
    ConsoleMessage,
    Page,
    Playwright,
    sync_playwright,
)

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
def chromium(playwright: Playwright) -> Iterator[Browser]:
    browser = playwright.chromium.launch(
        executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True
    )
    yield browser
    browser.close()


@pytest.fixture
def browser(chromium: Browser) -> Iterator[BrowserContext]:
    """A fresh browser context per test: its own localStorage (so no saved dock layout, with a
    tab one test brought to the front, hides the controls of the next), cookies and pages."""
    context = chromium.new_context(viewport={"width": 1600, "height": 1000})
    yield context
    context.close()


@pytest.fixture(autouse=True)
def fresh_match(request: pytest.FixtureRequest) -> None:
    """Every test on the shared console starts from the same match: the default weights, the
    match running and no robot failed, whatever the test before it left behind."""
    if "dashboard" not in request.fixturenames:
        return
    board: Dashboard = request.getfixturevalue("dashboard")
    params = board.http.get("/api/params").json()["params"]
    if any(p["value"] != p["default"] for p in params):
        assert board.http.post("/api/params/reset").status_code == 200
    match = board.http.get("/api/match").json()
    for robot in (match["sim"] or {}).get("failed", []):
        repair = board.http.post(f"/api/match/robots/{robot}/failure", json={"failed": False})
        assert repair.status_code == 200
    if match["state"] != "running":
        assert board.http.post("/api/match/start").status_code == 200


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

"""The dashboard's speed in headless Chromium: draws per second by the page's own counters while
the stream runs at the loop's 60 Hz, with 6 overlays on, beside the same page with none; and the
loop's rate with that page open, beside the loop with no page at all (all in one run).

A draw happens only for a new frame, so the page's draw rate is at most the stream's rate; the
figure is the draw interval (1 / draws per second) so that lower is better, as for every case.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING

from server.benchmarks.harness import Case
from server.benchmarks.live import TOKEN, live_console, loop_hz
from server.errors import UserError

if TYPE_CHECKING:
    from playwright.sync_api import Page

CHROMIUM = "/usr/bin/chromium"
VIEWPORT = {"width": 1600, "height": 1000}
TARGET_FPS = 55.0
LOOP_DROP = 0.02
_SUBSCRIBER = """
import asyncio, json, sys, time
import websockets
async def main(url, keys, seconds):
    async with websockets.connect(url) as ws:
        await ws.send(json.dumps({"type": "subscribe", "fields": keys}))
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            await ws.recv()
asyncio.run(main(sys.argv[1], sys.argv[2].split(","), float(sys.argv[3])))
"""


def _page_rates(page: Page, seconds: float) -> tuple[float, float, float]:
    """Median over one-second windows of the page's draws/s, frames/s received, and ms/draw."""
    draws, streams, ms = [], [], []
    for _ in range(max(1, round(seconds))):
        page.wait_for_timeout(1000)
        rates = page.evaluate(
            "[window.__maps.renderFps, window.__maps.streamFps, window.__maps.drawMs]"
        )
        draws.append(rates[0])
        streams.append(rates[1])
        ms.append(rates[2])
    return statistics.median(draws), statistics.median(streams), statistics.median(ms)


def _six_overlays(page: Page, robots: list[int]) -> None:
    keys: list[tuple[str, int | None, str]] = [
        ("attack_goto", robots[0], ""),
        ("attack_goto", robots[1], ""),
        ("defend_goto", robots[0], ""),
    ]
    keys += [("attack_goto", robots[0], "clear path to ball"), ("action_selection", None, "")]
    keys += [("kick_to", None, "")]
    for kind, robot, element in keys:
        page.get_by_test_id("overlay-kind").select_option(kind)
        if robot is not None:
            page.get_by_test_id("overlay-robot").select_option(str(robot))
        page.get_by_test_id("overlay-element").select_option(element)
        page.get_by_test_id("overlay-add").click()
    page.wait_for_function(
        "document.querySelectorAll('[data-testid=overlay-list] li').length === 6"
    )


def cases(quick: bool) -> list[Case]:
    try:
        from playwright.sync_api import sync_playwright  # noqa: PLC0415 (a test dependency)
    except ModuleNotFoundError:
        raise UserError("bench dashboard needs playwright (pip install playwright)") from None
    if not Path(CHROMIUM).exists():
        raise UserError(f"bench dashboard needs Chromium at {CHROMIUM}") from None
    seconds = 3.0 if quick else 8.0
    with live_console() as (port, loop), sync_playwright() as p:
        url = f"http://127.0.0.1:{port}"
        alone_hz = loop_hz(loop, seconds)
        browser = p.chromium.launch(
            executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"], headless=True
        )
        try:
            page = browser.new_page(viewport=VIEWPORT)  # type: ignore[arg-type]
            page.goto(f"{url}/?token={TOKEN}")
            page.wait_for_function("window.__maps && window.__maps.frames > 30", timeout=60_000)
            page.get_by_test_id("overlay-remove-kick_to").click()  # the page with no overlay
            page.wait_for_timeout(1000)
            bare_fps, bare_stream, bare_ms = _page_rates(page, seconds)
            robots = [r.id for r in loop.latest.world.home if r.role.value != "goalie"]  # type: ignore[union-attr]
            _six_overlays(page, robots)
            page.wait_for_timeout(1500)
            with_page: dict[str, float] = {}

            def watch_loop() -> None:
                with_page["hz"] = loop_hz(loop, seconds)

            watcher = threading.Thread(target=watch_loop)
            watcher.start()
            six_fps, six_stream, six_ms = _page_rates(page, seconds)
            watcher.join()
        finally:
            browser.close()
        # The same six fields to a client that only reads (in its own process, as a browser):
        # what the loop pays for the stream's fields, without any page.
        a, b = robots[0], robots[1]
        keys = f"attack_goto/{a},attack_goto/{b},defend_goto/{a},attack_goto/{a}:clear path to ball"
        reader = subprocess.Popen(
            [
                sys.executable,
                "-c",
                _SUBSCRIBER,
                f"ws://127.0.0.1:{port}/ws/live",
                keys + ",action_selection,kick_to",
                str(seconds + 2),
            ]
        )
        time.sleep(1.0)
        reader_hz = loop_hz(loop, seconds)
        reader.wait(30)
    open_hz = with_page["hz"]
    return [
        Case(
            "dashboard draw interval, 6 overlays, stream at 60 Hz (1600x1000)",
            1e6 / six_fps if six_fps else float("inf"),
            "the same page with no overlay",
            1e6 / bare_fps if bare_fps else float("inf"),
            target_us=round(1e6 / TARGET_FPS, 1),
            extra={
                "draws_per_s": round(six_fps, 1),
                "baseline_draws_per_s": round(bare_fps, 1),
                "frames_per_s_received": round(six_stream, 1),
                "baseline_frames_per_s_received": round(bare_stream, 1),
                "ms_per_draw": round(six_ms, 2),
                "baseline_ms_per_draw": round(bare_ms, 2),
            },
        ),
        Case(
            "loop period with the dashboard open (6 overlays)",
            1e6 / open_hz if open_hz else float("inf"),
            "loop period with no page",
            1e6 / alone_hz if alone_hz else float("inf"),
            target_us=round(1e6 / alone_hz * (1 + LOOP_DROP), 1) if alone_hz else None,
            extra={
                "rate_hz_page_open": round(open_hz, 2),
                "rate_hz_alone": round(alone_hz, 2),
                "rate_hz_six_fields_to_a_reader_without_page": round(reader_hz, 2),
            },
        ),
    ]

"""Seek to the first frame drawn in the page (issue 12's target: <= 150 ms).

A 10-minute recording (a simulated minute through the real loop, written ten times over, as
``bench replay`` builds it) is served by ``maps-console replay FILE`` in its own process (real
uvicorn, review mode); Debian's Chromium opens it through Playwright. Each sample clicks the
timeline at a random place and times, in the page, from the pointer going down to the first
draw of the field after the frame of that time came in (the frame's time is the newest tick at
or before the clicked time). Baseline, in the same page: a speed change, the round trip of a
replay op that sends no frame (answered by the status), the floor for any seek.
"""

from __future__ import annotations

import contextlib
import random
import re
import statistics
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from server.benchmarks.harness import Case
from server.benchmarks.replay import TICK_NS, _match, _shifted, _write
from server.errors import UserError
from server.recording.writer import FIELDS_EVERY_TICKS

CHROMIUM = "/usr/bin/chromium"
FIRST_FRAME_WAIT_S = 120.0
"""How long the page may take to show a 10-minute recording's first frame (0.3 s when quiet)."""
_URL = re.compile(r"(http://127\.0\.0\.1:\d+/\?token=\S+)")

_ARM = """([tick]) => {
  const timeline = document.querySelector('[data-testid=replay-timeline]');
  const panel = document.querySelector('[data-testid=replay-panel]');
  window.__seek = new Promise((resolve) => {
    window.addEventListener('pointerdown', (e) => {
      const t0 = performance.now();
      const rect = timeline.getBoundingClientRect();
      const start = Number(timeline.dataset.start), end = Number(timeline.dataset.end);
      const f = Math.min(Math.max((e.clientX - rect.left) / rect.width, 0), 1);
      const target = Math.round(start + f * (end - start));
      const near = () => {
        const t = Number(panel.dataset.t);
        return t <= target && target - t <= 2 * tick;
      };
      let drawsAtFrame = null;
      const watch = new MutationObserver(() => {
        if (drawsAtFrame === null && near()) drawsAtFrame = window.__maps.draws;
      });
      watch.observe(panel, { attributes: true, attributeFilter: ['data-t'] });
      const poll = () => {
        if (drawsAtFrame !== null && window.__maps.draws > drawsAtFrame) {
          watch.disconnect();
          resolve({ ms: performance.now() - t0, t: Number(panel.dataset.t), target });
        } else setTimeout(poll, 0);
      };
      poll();
    }, { capture: true, once: true });
  });
}"""

_SPEED = """([speed]) => new Promise((resolve) => {
  const panel = document.querySelector('[data-testid=replay-panel]');
  const select = document.querySelector('[data-testid=replay-speed]');
  const t0 = performance.now();
  const watch = new MutationObserver(() => {
    if (panel.dataset.speed === speed) { watch.disconnect(); resolve(performance.now() - t0); }
  });
  watch.observe(panel, { attributes: true, attributeFilter: ['data-speed'] });
  select.value = speed;
  select.dispatchEvent(new Event('change'));
})"""


@contextlib.contextmanager
def _review(path: Path) -> Iterator[str]:
    """``maps-console replay FILE`` on an ephemeral port; its dashboard URL (with the token)."""
    server = subprocess.Popen(
        [sys.executable, "-m", "server", "replay", str(path), "--port", "0"],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert server.stdout is not None
        for line in server.stdout:
            found = _URL.search(line)
            if found:
                yield found.group(1)
                return
        raise RuntimeError("maps-console replay did not print its address")
    finally:
        server.terminate()
        server.wait(10)


def _measure(url: str, name: str, samples: int) -> tuple[list[float], list[float]]:
    from playwright.sync_api import TimeoutError as PlaywrightTimeout  # noqa: PLC0415
    from playwright.sync_api import sync_playwright  # noqa: PLC0415  (a browser only here)

    rng = random.Random(0)
    seeks: list[float] = []
    floor: list[float] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM, args=["--headless", "--no-sandbox", "--disable-gpu"]
        )
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.goto(f"{url}&rec={name}")
        try:
            page.wait_for_function(
                "document.querySelector('[data-testid=replay-panel]')?.dataset.seq",
                timeout=FIRST_FRAME_WAIT_S * 1e3,
            )
        except PlaywrightTimeout:
            raise UserError(
                f"bench replay-page: the page showed no frame of {name} "
                f"within {FIRST_FRAME_WAIT_S:.0f} s of opening it"
            ) from None
        timeline = page.get_by_test_id("replay-timeline")
        timeline.scroll_into_view_if_needed()
        box = timeline.bounding_box()
        assert box is not None
        last = 0.0
        for i in range(samples + 3):  # the first three warm the page and the server up
            f = rng.uniform(0.02, 0.98)
            while abs(f - last) < 0.05:  # far from the frame shown: a real seek
                f = rng.uniform(0.02, 0.98)
            last = f
            page.evaluate(_ARM, [TICK_NS])
            page.mouse.click(box["x"] + f * box["width"], box["y"] + box["height"] / 2)
            result: dict[str, Any] = page.evaluate("window.__seek")
            assert result["t"] <= result["target"], result
            speed = "2" if i % 2 else "1"
            took = float(page.evaluate(_SPEED, [speed]))
            if i >= 3:
                seeks.append(float(result["ms"]) * 1e3)
                floor.append(took * 1e3)
        browser.close()
    return seeks, floor


def cases(quick: bool) -> list[Case]:
    minute = _match(600 if quick else 3600)
    copies = 2 if quick else 10
    with tempfile.TemporaryDirectory() as tmp:
        path = _write(Path(tmp), _shifted(minute, copies), FIELDS_EVERY_TICKS)
        with _review(path) as url:
            seeks, floor = _measure(url, path.name, 20 if quick else 60)
    return [
        Case(
            f"seek to the first frame drawn in the page, {copies}-minute recording (median)",
            statistics.median(seeks),
            "a replay op's round trip without a frame (speed), median",
            statistics.median(floor),
            target_us=150_000.0,
            extra={
                "seek_p90_us": round(float(np.percentile(seeks, 90)), 1),
                "seek_max_us": round(max(seeks), 1),
                "seeks": len(seeks),
            },
        )
    ]

"""The field view's pixels as the operator sees them: a screenshot of its box (both stacked
canvases, composited by the browser), decoded, and counts of the painter's colours in it."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt
from playwright.sync_api import Page

# The painter's colours (web/src/field_state.ts, MARK; the pitch and teams in field_view.ts).
COLOURS: dict[str, tuple[int, int, int]] = {
    "green": (31, 107, 53),
    "yellow": (245, 207, 0),
    "blue": (47, 111, 224),
    "orange": (255, 122, 0),
    "failed": (255, 31, 31),
    "failed_fill": (110, 110, 110),
    "goto": (140, 230, 255),
    "kick": (255, 64, 64),
    "halted": (224, 16, 42),
    "paused": (255, 176, 0),
    "resetting": (0, 200, 255),
    "disconnected": (154, 164, 174),
}
TOLERANCE = 24
"""Sum of the channels' differences within which a pixel counts as a colour."""


def field_image(page: Page) -> npt.NDArray[np.int16]:
    """RGB pixels (CSS pixels: the screenshot's scale) of the field view, shape (h, w, 3)."""
    png = page.get_by_test_id("field-canvas").screenshot()
    bgr = cv2.imdecode(np.frombuffer(png, dtype=np.uint8), cv2.IMREAD_COLOR)
    return bgr[:, :, ::-1].astype(np.int16)


def count(page: Page, box: tuple[float, float, float, float] | None = None) -> dict[str, Any]:
    """Counts of each colour in the field view, or in ``box`` (page x, y, w, h) of it; with the
    mean brightness and the number of pixels looked at."""
    image = field_image(page)
    if box is not None:
        r = page.get_by_test_id("field-canvas").bounding_box()
        assert r is not None
        x0, y0 = max(0, round(box[0] - r["x"])), max(0, round(box[1] - r["y"]))
        image = image[y0 : y0 + round(box[3]), x0 : x0 + round(box[2])]
    counts: dict[str, Any] = {
        name: int((np.abs(image - np.array(rgb)).sum(axis=2) < TOLERANCE).sum())
        for name, rgb in COLOURS.items()
    }
    counts["mean"] = float(image.mean())
    counts["total"] = int(image.shape[0] * image.shape[1])
    return counts


def top_band(page: Page) -> tuple[float, float, float, float]:
    """The strip along the top of the field view where the state's banner goes."""
    r = page.get_by_test_id("field-canvas").bounding_box()
    assert r is not None
    return (r["x"] + 6, r["y"] + 4, r["width"] - 12, 10.0)


def settle(
    read: Callable[[], dict[str, Any]], ok: Callable[[dict[str, Any]], bool], timeout_s: float = 10
) -> dict[str, Any]:
    """``read()`` again until ``ok`` holds of it (the canvas is repainted on the next animation
    frame after the state that changes it, later still under load), or the time is up; the
    last reading either way, for the caller's assertion."""
    deadline = time.monotonic() + timeout_s
    reading = read()
    while not ok(reading) and time.monotonic() < deadline:
        time.sleep(0.1)
        reading = read()
    return reading

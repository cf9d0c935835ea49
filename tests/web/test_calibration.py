"""The calibration page in a real browser against a real console (the simulator's camera): it
shows the image and what vision classifies, sampling a marker colour refits the server's profile,
clicked field points give the true homography, save writes a loadable file, no token no edits."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from playwright.sync_api import Page, expect

from server.console.app import create_app
from server.console.runtime import Console
from server.console.settings import ConsoleSettings
from server.field import FieldSpec
from server.vision.calibration import Calibration, load_calibration
from tests.console.servers import TOKEN, ServerThread
from tests.web.conftest import Opener

YELLOW_RGB = (230, 220, 0)
BLUE_RGB = (20, 90, 220)


class Calibrating:
    def __init__(self, server: ServerThread, folder: Path) -> None:
        self.url = server.base_url
        self.folder = folder
        self.server = server

    @property
    def console(self) -> Console:
        console: Console | None = self.server.server.config.app.state.console  # type: ignore[union-attr]
        assert console is not None
        return console


@pytest.fixture(scope="module")
def desk(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Calibrating]:
    """A console of its own: these tests change its calibration and write files."""
    folder = tmp_path_factory.mktemp("calibrations")
    settings = ConsoleSettings(
        token=TOKEN, record=None, presets=folder / "presets", calibrations=folder, viser_port=-1
    )
    with ServerThread(create_app(settings)) as server:
        desk = Calibrating(server, folder)
        deadline = time.monotonic() + 20
        while desk.console.loop.latest_image is None:
            assert time.monotonic() < deadline, "the loop never produced a camera frame"
            time.sleep(0.05)
        yield desk


def open_calibration(
    open_page: Opener, desk: Calibrating, token: bool = True
) -> tuple[Page, list[str]]:
    page, errors = open_page(f"{desk.url}/calibrate" + (f"?token={TOKEN}" if token else ""))
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=20_000)
    page.wait_for_function(
        "Number(document.querySelector('[data-testid=calib-image]').dataset.frames) >= 1"
    )
    assert errors == []
    return page, errors


def frames(page: Page) -> int:
    return int(page.get_by_test_id("calib-image").get_attribute("data-frames") or "0")


def wait_new_frame(page: Page) -> None:
    seen = frames(page)
    page.wait_for_function(
        f"Number(document.querySelector('[data-testid=calib-image]').dataset.frames) > {seen}"
    )


def canvas_stats(page: Page) -> dict[str, float]:
    """Spread of the canvas's pixels and counts of the exact yellow and blue class colours."""
    stats: dict[str, float] = page.evaluate(
        """([yellow, blue]) => {
            const c = document.querySelector('[data-testid=calib-image]');
            const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
            let sum = 0, sq = 0, y = 0, b = 0;
            const same = (i, rgb) => d[i] === rgb[0] && d[i + 1] === rgb[1] && d[i + 2] === rgb[2];
            for (let i = 0; i < d.length; i += 4) {
                const v = d[i + 1];
                sum += v; sq += v * v;
                if (same(i, yellow)) y++;
                if (same(i, blue)) b++;
            }
            const n = d.length / 4;
            return {std: Math.sqrt(sq / n - (sum / n) ** 2), yellow: y, blue: b, width: c.width};
        }""",
        [YELLOW_RGB, BLUE_RGB],
    )
    return stats


def click_pixel(page: Page, u: float, v: float) -> None:
    """Click the canvas where image pixel (u, v) is shown."""
    canvas = page.get_by_test_id("calib-image")
    box = canvas.bounding_box()
    assert box is not None
    w, h = page.evaluate(
        "() => { const c = document.getElementById('calib-canvas'); return [c.width, c.height]; }"
    )
    canvas.click(position={"x": (u + 0.5) * box["width"] / w, "y": (v + 0.5) * box["height"] / h})


def test_page_shows_the_camera_image_and_what_vision_classifies(
    desk: Calibrating, open_page: Opener, artifacts: Path
) -> None:
    page, errors = open_calibration(open_page, desk)
    w, _ = desk.console.loop.calibration.image_size
    plain = canvas_stats(page)
    assert plain["width"] == w
    assert plain["std"] > 10  # a picture, not a blank
    assert plain["yellow"] < 50  # rendered robots are shaded, not the exact class colour
    page.get_by_test_id("calib-overlay-toggle").check()
    wait_new_frame(page)
    wait_new_frame(page)
    painted = canvas_stats(page)
    assert painted["yellow"] > 100 and painted["blue"] > 100  # five robots of each team
    page.screenshot(path=str(artifacts / "calibration.png"))
    assert errors == []


def find_yellow_patch(page: Page) -> tuple[int, int, list[int]]:
    """An image pixel inside a yellow marker (its 5x5 patch all yellowish), and its RGB."""
    found: tuple[int, int, list[int]] = page.evaluate(
        """() => {
            const c = document.getElementById('calib-canvas');
            const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
            const yellowish = (x, y) => {
                const i = 4 * (y * c.width + x);
                return d[i] > 150 && d[i + 1] > 140 && d[i + 2] < 90;
            };
            for (let y = 3; y < c.height - 3; y++) for (let x = 3; x < c.width - 3; x++) {
                let all = true;
                for (let dy = -2; dy <= 2 && all; dy++)
                    for (let dx = -2; dx <= 2 && all; dx++) all = yellowish(x + dx, y + dy);
                if (all) {
                    const i = 4 * (y * c.width + x);
                    return [x, y, [d[i], d[i + 1], d[i + 2]]];
                }
            }
            return [-1, -1, []];
        }"""
    )
    return found


def test_sampling_a_marker_colour_refits_the_servers_profile(
    desk: Calibrating, open_page: Opener
) -> None:
    page, errors = open_calibration(open_page, desk)
    page.get_by_test_id("calib-live").uncheck()  # sample the frozen image that is shown
    page.wait_for_timeout(500)
    before = desk.console.loop.calibration.profile
    u, v, rgb = find_yellow_patch(page)
    assert u >= 0, "no yellow marker in view"
    page.get_by_test_id("calib-class-yellow").click()
    click_pixel(page, u, v)
    expect(page.get_by_test_id("feedback")).to_contain_text("applied", timeout=10_000)
    expect(page.get_by_test_id("calib-sample-count")).to_have_text("yellow: 25 samples")
    after = desk.console.loop.calibration.profile
    assert after != before
    yellow = next(c for c in after.classes if c.name == "yellow")
    b, g, r = yellow.bgr
    assert np.abs(np.array([r, g, b]) - np.array(rgb)).max() < 40  # fitted to what was clicked
    assert errors == []


def test_clicked_field_points_give_the_true_homography_and_save_loads_back(
    desk: Calibrating, open_page: Opener
) -> None:
    page, errors = open_calibration(open_page, desk)
    page.get_by_test_id("calib-live").uncheck()
    truth: Calibration = desk.console.loop.calibration
    f = FieldSpec()
    hl, hw = f.half_length_m, f.half_width_m
    # The page offers these presets in this order: it fills each new point with the next one.
    corners = np.array([[-hl, hw], [-hl, -hw], [hl, -hw], [hl, hw], [0.0, 0.0]])
    page.get_by_test_id("calib-mode-points").check()
    for u, v in truth.field_to_px(corners):
        click_pixel(page, float(u) - 0.5, float(v) - 0.5)
    expect(page.get_by_test_id("calib-point-list").locator("li")).to_have_count(5)
    assert page.get_by_test_id("calib-point-x-2").input_value() == str(hl)
    page.get_by_test_id("calib-apply").click()
    expect(page.get_by_test_id("feedback")).to_contain_text("homography applied", timeout=10_000)
    rms_m = float(page.get_by_test_id("calib-error").get_attribute("data-error-m") or "nan")
    assert rms_m < 0.005  # five clicks: the fit's own residual, within screen-pixel rounding
    fitted = desk.console.loop.calibration
    assert fitted is not truth
    grid = np.array([[u, v] for u in range(40, 760, 90) for v in range(90, 500, 60)], float)
    worst_m = np.abs(fitted.px_to_field(grid) - truth.px_to_field(grid)).max()
    assert worst_m < 0.02  # within 2 cm of the simulator's true calibration over the field

    page.get_by_test_id("calib-save-name").fill("browser-cam")
    page.get_by_test_id("calib-save").click()
    expect(page.get_by_test_id("feedback")).to_contain_text("saved", timeout=10_000)
    loaded = load_calibration(desk.folder / "browser-cam.json")
    assert np.allclose(loaded.H_field_from_px, fitted.H_field_from_px)
    expect(page.get_by_test_id("calib-saved")).to_contain_text("browser-cam")
    assert errors == []


def test_without_the_token_the_page_is_read_only(desk: Calibrating, open_page: Opener) -> None:
    page, errors = open_calibration(open_page, desk, token=False)
    before = desk.console.loop.calibration
    for testid in ("calib-class-yellow", "calib-fit", "calib-apply", "calib-save"):
        expect(page.get_by_test_id(testid)).to_be_disabled()
    expect(page.get_by_test_id("calib-overlay-toggle")).to_be_enabled()  # viewing is open
    expect(page.get_by_test_id("access")).to_contain_text("read-only")
    click_pixel(page, 100, 100)
    expect(page.get_by_test_id("feedback")).to_contain_text("read-only")
    assert desk.console.loop.calibration is before
    assert errors == []

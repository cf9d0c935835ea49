"""The dashboard at the match table's screen sizes: every weight control can be reached and
works, HALT stays on a phone's screen and halts, and an operator's arrangement of the panels
survives a reload ("Reset layout" brings the default back). Screenshots of each size are kept."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from playwright.sync_api import BrowserContext, Page, expect

from tests.console.servers import TOKEN
from tests.web.conftest import Dashboard

DESKTOP_SIZES = [(1920, 1080), (1600, 1000), (1280, 720), (1024, 700)]
PHONE = (390, 844)


def open_at(browser: BrowserContext, url: str, width: int, height: int) -> tuple[Page, list[str]]:
    page = browser.new_page()
    page.set_viewport_size({"width": width, "height": height})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url)
    page.evaluate("localStorage.clear()")  # each size starts from the default arrangement
    page.reload()
    expect(page.get_by_test_id("connection")).to_have_text("live", timeout=20_000)
    page.wait_for_function("window.__maps && window.__maps.frames > 5", timeout=20_000)
    return page, errors


def server_values(dashboard: Dashboard) -> dict[str, float]:
    params = dashboard.http.get("/api/params").json()["params"]
    return {p["name"]: p["value"] for p in params}


def wait_value(dashboard: Dashboard, name: str, expected: float, step: float) -> float:
    deadline = time.monotonic() + 5.0
    value = server_values(dashboard)[name]
    while abs(value - expected) > step * 0.51 and time.monotonic() < deadline:
        time.sleep(0.05)
        value = server_values(dashboard)[name]
    return value


# Is the element at the centre of ``el`` (after scrolling it into its panel's view) el itself?
AT_ITS_CENTRE = """(el) => {
    el.scrollIntoView({block: 'center', inline: 'center'});
    const r = el.getBoundingClientRect();
    const x = r.left + r.width / 2, y = r.top + r.height / 2;
    const inside = x >= 0 && y >= 0 && x < innerWidth && y < innerHeight;
    return {ok: inside && document.elementFromPoint(x, y) === el, x, y};
}"""


@pytest.mark.parametrize(("width", "height"), DESKTOP_SIZES)
def test_every_weight_control_is_reachable_and_changes_the_server(
    dashboard: Dashboard, browser: BrowserContext, artifacts: Path, width: int, height: int
) -> None:
    page, errors = open_at(browser, f"{dashboard.url}/?token={TOKEN}", width, height)
    specs = dashboard.http.get("/api/params").json()["params"]
    assert len(specs) >= 20
    page.screenshot(path=str(artifacts / f"dashboard-{width}x{height}.png"))
    try:
        for spec in specs:
            name, step = spec["name"], spec["step"]
            row = page.get_by_test_id(f"param-{name}")
            slider = row.locator("input[type=range]")
            number = row.locator("input[type=number]")
            hit = slider.evaluate(AT_ITS_CENTRE)
            assert hit["ok"], f"{name}'s slider is covered at {width}x{height}"
            # A click on the track away from the thumb moves it there, and the server follows.
            before = server_values(dashboard)[name]
            low_half = before < (spec["min"] + spec["max"]) / 2
            box = slider.bounding_box()
            assert box is not None
            page.mouse.click(box["x"] + box["width"] * (0.8 if low_half else 0.2), hit["y"])
            shown = float(slider.input_value())
            # At least a step (a switch such as reallocation has only its two ends).
            moved = abs(shown - before) >= step * 0.99
            assert moved, f"{name}: the click did not move the slider"
            got = wait_value(dashboard, name, shown, step)
            assert abs(got - shown) <= step * 0.51, (name, got, shown)
            # The number box: a typed value reaches the server.
            hit = number.evaluate(AT_ITS_CENTRE)
            assert hit["ok"], f"{name}'s number box is covered at {width}x{height}"
            target = spec["min"] if not low_half else spec["max"]
            number.fill(str(target))
            number.press("Enter")
            assert abs(wait_value(dashboard, name, target, step) - target) <= step * 0.51
    finally:
        dashboard.http.post("/api/params/reset")
    entries = page.get_by_test_id("change-log-entry")
    expect(entries.first).to_contain_text("dashboard")
    page.close()
    assert errors == []


def test_on_a_phone_halt_stays_on_screen_and_halts(
    dashboard: Dashboard, browser: BrowserContext, artifacts: Path
) -> None:
    page, errors = open_at(browser, f"{dashboard.url}/?token={TOKEN}", *PHONE)
    assert page.evaluate("window.__maps.layout()") == "phone"
    halt = page.get_by_test_id("halt-button")
    page.screenshot(path=str(artifacts / "dashboard-390x844.png"))
    try:
        for scroll in (0, 600, 5000):  # however far the operator has scrolled
            page.evaluate(f"document.getElementById('layout').scrollTo(0, {scroll})")
            box = halt.bounding_box()
            assert box is not None
            assert box["x"] >= 0 and box["x"] + box["width"] <= PHONE[0]
            assert box["y"] >= 0 and box["y"] + box["height"] <= PHONE[1]
            assert halt.evaluate(AT_ITS_CENTRE.replace("el.scrollIntoView", "void"))["ok"]
        page.screenshot(path=str(artifacts / "dashboard-390x844-scrolled.png"))
        halt.click()
        expect(page.get_by_test_id("run-state")).to_have_text("halted")
        assert dashboard.http.get("/api/health").json()["state"] == "halted"
    finally:
        dashboard.http.post("/api/match/start")
    page.close()
    assert errors == []


def test_tablet_width_is_one_column(
    dashboard: Dashboard, browser: BrowserContext, artifacts: Path
) -> None:
    page, errors = open_at(browser, f"{dashboard.url}/?token={TOKEN}", 800, 1100)
    assert page.evaluate("window.__maps.layout()") == "column"
    lefts = page.evaluate(
        "[...document.querySelectorAll('.column-panel')].map(p => p.getBoundingClientRect().left)"
    )
    assert len(lefts) >= 8 and len({round(x) for x in lefts}) == 1
    page.screenshot(path=str(artifacts / "dashboard-800x1100.png"), full_page=True)
    page.close()
    assert errors == []


def weights_width(page: Page) -> float:
    box = page.get_by_test_id("panel-weights").bounding_box()
    assert box is not None
    return box["width"]


def test_a_saved_layout_survives_a_reload_and_resets(
    dashboard: Dashboard, browser: BrowserContext
) -> None:
    page, errors = open_at(browser, f"{dashboard.url}/?token={TOKEN}", 1600, 1000)
    before = weights_width(page)
    field = page.get_by_test_id("panel-field").bounding_box()
    assert field is not None
    edge_x = field["x"] + field["width"]
    # The sash between the field and the weights: the vertical one at the field's right edge.
    sash = page.evaluate(
        """(x) => {
            for (const s of document.querySelectorAll('.dv-sash')) {
                const r = s.getBoundingClientRect();
                if (r.height > 200 && Math.abs(r.left + r.width / 2 - x) < 8)
                    return [r.left + r.width / 2, r.top + r.height / 2];
            }
            return null;
        }""",
        edge_x,
    )
    assert sash is not None
    page.mouse.move(sash[0], sash[1])
    page.mouse.down()
    page.mouse.move(sash[0] - 150, sash[1], steps=8)
    page.mouse.up()
    widened = weights_width(page)
    assert widened > before + 100
    page.wait_for_timeout(500)  # the layout is saved a moment after the last change
    page.reload()
    expect(page.get_by_test_id("connection")).to_have_text("live", timeout=20_000)
    assert abs(weights_width(page) - widened) <= 3
    page.get_by_test_id("layout-reset").click()
    assert abs(weights_width(page) - before) <= 3
    page.reload()
    expect(page.get_by_test_id("connection")).to_have_text("live", timeout=20_000)
    assert abs(weights_width(page) - before) <= 3
    page.close()
    assert errors == []

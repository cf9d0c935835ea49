"""The dashboard in a real browser: it loads cleanly, draws the live match, shows working
fields with a probe that matches the server, tunes weights, controls the match and halts it."""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

from playwright.sync_api import Page, expect

from tests.console.servers import TOKEN
from tests.web.conftest import Dashboard, Opener
from tests.web.pixels import count


def wait_live(page: Page) -> None:
    expect(page.get_by_test_id("connection")).to_have_text("live", timeout=20_000)
    page.wait_for_function("window.__maps && window.__maps.frames > 5", timeout=20_000)


def test_page_loads_and_draws(dashboard: Dashboard, open_page: Opener, artifacts: Path) -> None:
    page, errors = open_page(f"{dashboard.url}/?token={TOKEN}")
    wait_live(page)
    page.wait_for_timeout(800)
    page.screenshot(path=str(artifacts / "dashboard.png"))
    assert errors == []


def test_field_canvas_draws_field_and_robots_and_moves(
    dashboard: Dashboard, open_page: Opener
) -> None:
    page, errors = open_page(f"{dashboard.url}/?token={TOKEN}")
    wait_live(page)
    # With every overlay hidden, the pitch itself shows: green carpet, 5 yellow and 5 blue robots.
    page.get_by_test_id("overlay-toggle-kick_to").uncheck()
    page.wait_for_timeout(300)
    counts = count(page)
    robot_px = counts["total"] * 0.0015  # a robot covers ~0.5 % of the canvas; 5 of each team
    assert counts["green"] > counts["total"] * 0.3
    assert counts["yellow"] > 5 * robot_px
    assert counts["blue"] > 5 * robot_px
    assert counts["orange"] > 10
    first = page.get_by_test_id("field-canvas").screenshot()
    page.wait_for_timeout(1200)
    assert page.get_by_test_id("field-canvas").screenshot() != first  # the match moves
    seq = int(page.get_by_test_id("frame-seq").text_content() or "0")  # a hidden tab: its text
    assert seq > 10
    assert errors == []


def test_overlay_draws_and_probe_matches_the_server(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    page, errors = open_page(f"{dashboard.url}/?token={TOKEN}")
    wait_live(page)
    state = dashboard.http.get("/api/state").json()
    robot = next(r for r in state["world"]["home"] if r["role"] != "goalie")["id"]
    key = f"attack_goto/{robot}"
    page.get_by_test_id("overlay-kind").select_option("attack_goto")
    page.get_by_test_id("overlay-robot").select_option(str(robot))
    page.get_by_test_id("overlay-add").click()
    expect(page.get_by_test_id(f"overlay-{key}")).to_be_visible()
    page.get_by_test_id(f"overlay-active-{key}").check()  # the operator picks the heat map
    expect(page.get_by_test_id(f"overlay-range-{key}")).not_to_have_text("", timeout=10_000)
    before = count(page)
    assert before["green"] < before["total"] * 0.2  # the heat map covers the carpet
    try:
        assert dashboard.http.post("/api/match/pause").status_code == 200
        page.wait_for_timeout(400)  # the last running tick's grid is the one on the page
        state = dashboard.http.get("/api/state").json()
        ball = state["world"]["ball"]
        spec = dashboard.console.loop.latest.world.field  # type: ignore[union-attr]
        iy, ix = spec.cell_of(ball["x"], ball["y"])
        point = page.evaluate(f"window.__maps.pagePoint({ball['x']}, {ball['y']})")
        page.mouse.move(point[0], point[1])
        expect(page.get_by_test_id("probe-total")).to_be_visible(timeout=5_000)
        cell = page.get_by_test_id("probe-cell")
        assert (cell.get_attribute("data-iy"), cell.get_attribute("data-ix")) == (str(iy), str(ix))
        exact = dashboard.http.get("/api/fields", params={"key": key}).json()
        grid = page.get_by_test_id(f"probe-value-{key}").get_attribute("data-value")
        total = exact["total"]
        span = max(map(max, total)) - min(map(min, total))
        assert abs(float(grid or "nan") - total[iy][ix]) <= span / 510 + 1e-3
        expect(page.get_by_test_id("probe-total")).to_have_attribute(
            "data-value", str(total[iy][ix]).removesuffix(".0"), timeout=5_000
        )
        for name, values in exact["elements"].items():
            shown = page.get_by_test_id(f"probe-element-{name}").get_attribute("data-value")
            assert float(shown or "nan") == values[iy][ix]
        assert page.evaluate(f"window.__maps.chosen({key!r})") == exact["chosen"]
        page.screenshot(path=str(artifacts / "dashboard-overlay-probe.png"))
    finally:
        dashboard.http.post("/api/match/start")
    assert errors == []


def test_weight_control_changes_the_server_and_the_plans(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    page, errors = open_page(f"{dashboard.url}/?token={TOKEN}")
    wait_live(page)
    name = "base_ramp_height"
    row = page.get_by_test_id(f"param-{name}")
    kick_before = dashboard.http.get("/api/fields", params={"key": "kick_to"}).json()
    try:
        number = row.locator("input[type=number]")
        number.fill("120")
        number.press("Enter")
        expect(row).to_have_class("param changed", timeout=5_000)
        values = {p["name"]: p["value"] for p in dashboard.http.get("/api/params").json()["params"]}
        assert values[name] == 120.0
        # The next ticks plan with it: the kick-to field the plan came from has the steeper ramp.
        page.wait_for_timeout(200)
        kick_after = dashboard.http.get("/api/fields", params={"key": "kick_to"}).json()
        base_before = kick_before["elements"]["base field"]
        base_after = kick_after["elements"]["base field"]
        assert max(map(max, base_after)) > max(map(max, base_before)) + 50
        expect(page.get_by_test_id("change-log-entry").first).to_contain_text(f"{name} 40 → 120")
        # Out of range: refused with a message, the server keeps its value, the control too.
        number.fill("500")
        number.press("Enter")
        expect(page.get_by_test_id(f"param-message-{name}")).to_contain_text(
            "less than or equal to 200"
        )
        expect(page.get_by_test_id("feedback")).to_contain_text("refused")
        values = {p["name"]: p["value"] for p in dashboard.http.get("/api/params").json()["params"]}
        assert values[name] == 120.0
        expect(number).to_have_value("120")
        page.get_by_test_id("param-search").fill("corner")
        expect(page.get_by_test_id("param-base_corner_height")).to_be_visible()
        expect(row).to_be_hidden()
        page.screenshot(path=str(artifacts / "dashboard-weights.png"))
        page.get_by_test_id("param-search").fill("")
        # Presets: save this tuning, reset everything, load it back.
        page.get_by_test_id("preset-name").fill("steep-ramp")
        page.get_by_test_id("preset-save").click()
        expect(page.get_by_test_id("feedback")).to_contain_text("preset steep-ramp saved")
        page.get_by_test_id("params-reset-all").click()
        expect(number).to_have_value("40")
        page.get_by_test_id("preset-select").select_option("steep-ramp")
        page.get_by_test_id("preset-load").click()
        expect(number).to_have_value("120")
    finally:
        dashboard.http.post("/api/params/reset")
    # The browser logs the refused PUT (422) itself; nothing else may fail.
    assert [e for e in errors if "status of 422" not in e] == []


def test_without_the_token_the_controls_are_read_only(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    page, errors = open_page(f"{dashboard.url}/")
    page.evaluate("sessionStorage.clear()")
    page.reload()
    wait_live(page)
    expect(page.get_by_test_id("access")).to_contain_text("read-only")
    expect(page.get_by_test_id("param-base_ramp_height").locator("input").first).to_be_disabled()
    expect(page.get_by_test_id("halt-button")).to_be_disabled()
    expect(page.get_by_test_id("pause-button")).to_be_disabled()
    page.screenshot(path=str(artifacts / "dashboard-read-only.png"))
    assert errors == []


def radio_frames(dashboard: Dashboard, seconds: float) -> list[bool]:
    """HALT_ALL flags of the radio frames that went on the simulated air for ``seconds``."""
    from server.radio.frame import decode_body

    flags: list[bool] = []
    seen = -1
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        tick = dashboard.console.loop.latest
        if tick is not None and tick.seq != seen:
            seen = tick.seq
            for body in tick.radio_tx.split(b"\x00"):
                if body:
                    flags.append(decode_body(body).halt_all)
        time.sleep(0.002)
    return flags


def test_halt_from_the_page_stops_every_robot(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    page, errors = open_page(f"{dashboard.url}/?token={TOKEN}")
    wait_live(page)
    assert any(not halt for halt in radio_frames(dashboard, 0.5))  # plans on the air
    try:
        page.get_by_test_id("halt-button").click()
        expect(page.get_by_test_id("feedback")).to_contain_text("HALT: every robot stopped")
        expect(page.get_by_test_id("run-state")).to_have_text("halted")
        flags = radio_frames(dashboard, 0.6)
        assert flags and all(flags)  # only HALT_ALL frames go out
        loop = dashboard.console.loop
        before = loop.latest.sim.truth.home  # type: ignore[union-attr]
        time.sleep(0.5)
        after = loop.latest.sim.truth.home  # type: ignore[union-attr]
        for a, b in zip(before, after, strict=True):
            assert abs(a.x_m - b.x_m) + abs(a.y_m - b.y_m) < 0.01
        page.screenshot(path=str(artifacts / "dashboard-halted.png"))
        page.get_by_test_id("start-button").click()
        expect(page.get_by_test_id("run-state")).to_have_text("running")
        # The keyboard shortcut halts too.
        page.keyboard.press("Escape")
        expect(page.get_by_test_id("run-state")).to_have_text("halted")
    finally:
        dashboard.http.post("/api/match/start")
    assert errors == []


def test_viser_shows_the_dashboard_weights_and_cannot_change_them(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    name = "base_ramp_height"
    page, errors = open_page(f"{dashboard.url}/?token={TOKEN}")
    wait_live(page)
    viser, _ = open_page(dashboard.viser_url)
    label = viser.locator("label").filter(has_text=re.compile(f"^{name}$"))
    expect(label).to_be_visible(timeout=20_000)
    thumb = viser.locator(f'[id="{label.get_attribute("for")}"] [role=slider]')
    number = page.get_by_test_id(f"param-{name}").locator("input[type=number]")
    try:
        # Dashboard -> viser.
        number.fill("120")
        number.press("Enter")
        expect(thumb).to_have_attribute("aria-valuenow", "120", timeout=5_000)
        viser.wait_for_timeout(500)
        viser.screenshot(path=str(artifacts / "viser-3d.png"))
        # viser -> nothing: the 3D view holds no token, so its slider is read-only.
        thumb.focus()
        for _ in range(3):
            thumb.press("ArrowRight")
        viser.wait_for_timeout(500)
        expect(thumb).to_have_attribute("aria-valuenow", "120")
        expect(number).to_have_value("120")
        values = {p["name"]: p["value"] for p in dashboard.http.get("/api/params").json()["params"]}
        assert values[name] == 120.0
        log = dashboard.http.get("/api/params/log").json()
        assert "viser" not in str(log)
    finally:
        dashboard.http.post("/api/params/reset")
    assert errors == []


def test_frame_rate_with_six_overlays(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    """Measured, not asserted (no timing in tests): the page's draws per second with 6 layers."""
    page, errors = open_page(f"{dashboard.url}/?token={TOKEN}")
    wait_live(page)
    robots = [r["id"] for r in dashboard.http.get("/api/state").json()["world"]["home"]]
    field_robots = [
        r["id"]
        for r in dashboard.http.get("/api/state").json()["world"]["home"]
        if r["role"] != "goalie"
    ]
    assert robots
    keys = ["action_selection", *(f"attack_goto/{i}" for i in field_robots[:2])]
    keys += [f"defend_goto/{field_robots[0]}", f"attack_goto/{field_robots[0]}:clear path to ball"]
    for key in keys:
        kind, _, rest = key.partition("/")
        robot, _, element = rest.partition(":")
        page.get_by_test_id("overlay-kind").select_option(kind.split(":")[0])
        if robot:
            page.get_by_test_id("overlay-robot").select_option(robot)
        page.get_by_test_id("overlay-element").select_option(element or "")
        page.get_by_test_id("overlay-add").click()
    expect(page.get_by_test_id("overlay-list").locator("li")).to_have_count(6)
    page.wait_for_timeout(3500)
    measured = page.evaluate(
        "({fps: window.__maps.renderFps, ms: window.__maps.drawMs, "
        "stream: window.__maps.streamFps})"
    )
    (artifacts / "dashboard-fps.json").write_text(json.dumps(measured) + "\n")
    print(f"6 overlays: {measured}")
    page.screenshot(path=str(artifacts / "dashboard-six-overlays.png"))
    for key in keys:
        expect(page.get_by_test_id(f"overlay-range-{key}")).not_to_have_text("")
    assert measured["fps"] > 0
    assert errors == []

"""The field view says what is going on, as its legend says: a failed robot is crossed out in red,
a halt draws a red banner and no commands, a pause an amber banner with the commands faded, and a
lost stream dims the view and names the last frame's age. Checked on the canvas's own pixels."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from playwright.sync_api import Page, WebSocketRoute, expect

from tests.console.servers import TOKEN
from tests.web.conftest import Dashboard, Opener
from tests.web.pixels import count, settle, top_band


def open_live(open_page: Opener, dashboard: Dashboard) -> tuple[Page, list[str]]:
    page, errors = open_page(f"{dashboard.url}/?token={TOKEN}")
    expect(page.get_by_test_id("connection")).to_have_text("live", timeout=20_000)
    page.wait_for_function("window.__maps && window.__maps.frames > 5", timeout=20_000)
    page.get_by_test_id("overlay-toggle-kick_to").uncheck()  # the pitch and the marks only
    page.wait_for_timeout(300)
    return page, errors


def test_a_failed_robot_is_crossed_out(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    page, errors = open_live(open_page, dashboard)
    robot = next(r for r in dashboard.http.get("/api/state").json()["world"]["home"])["id"]

    def around() -> dict[str, Any]:
        point = page.evaluate(f"window.__maps.robotPoint({robot})")
        return count(page, (point[0] - 22, point[1] - 22, 44, 44))

    assert around()["failed"] == 0
    try:
        assert dashboard.http.post(f"/api/match/robots/{robot}/failure", json={"failed": True})
        expect(page.get_by_test_id(f"robot-health-{robot}")).to_have_text("failed")
        marks = settle(around, lambda m: m["failed"] > 20 and m["failed_fill"] > 20)
        assert marks["failed"] > 20 and marks["failed_fill"] > 20
        expect(page.get_by_test_id(f"robot-row-{robot}")).to_have_attribute("data-health", "failed")
        page.screenshot(path=str(artifacts / "dashboard-failed-robot.png"))
    finally:
        dashboard.http.post(f"/api/match/robots/{robot}/failure", json={"failed": False})
    expect(page.get_by_test_id(f"robot-health-{robot}")).to_have_text("ok")
    assert settle(around, lambda m: m["failed"] == 0)["failed"] == 0
    assert errors == []


def test_halt_and_pause_draw_their_banners_and_no_live_commands(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    page, errors = open_live(open_page, dashboard)
    running = count(page)
    assert running["goto"] > 30  # the goto arrows are drawn while running
    assert count(page, top_band(page))["halted"] == 0
    try:
        assert dashboard.http.post("/api/match/halt").status_code == 200
        page.wait_for_function("window.__maps.state() === 'halted'")
        page.wait_for_timeout(200)
        halted = count(page)
        assert halted["goto"] == 0 and halted["kick"] < 20  # nothing is sent, nothing is drawn
        band = count(page, top_band(page))
        assert band["halted"] > band["total"] * 0.4
        page.screenshot(path=str(artifacts / "dashboard-halted.png"))
        assert dashboard.http.post("/api/match/start").status_code == 200
        page.wait_for_function("window.__maps.state() === 'running'")
        assert dashboard.http.post("/api/match/pause").status_code == 200
        page.wait_for_function("window.__maps.state() === 'paused'")
        page.wait_for_timeout(200)
        paused = count(page)
        band = count(page, top_band(page))
        assert band["paused"] > band["total"] * 0.4 and band["halted"] == 0
        assert paused["goto"] < running["goto"] / 3  # the last commands, faded
        page.screenshot(path=str(artifacts / "dashboard-paused.png"))
    finally:
        dashboard.http.post("/api/match/start")
    page.wait_for_function("window.__maps.state() === 'running'")
    assert count(page, top_band(page))["paused"] == 0
    assert errors == []


def test_a_reset_while_paused_draws_the_new_kick_off_and_health_stays_calm(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    page, errors = open_live(open_page, dashboard)
    drawn = count(page)  # our robots (yellow, like the home goal's line), the opponents (blue)
    assert drawn["yellow"] > 1000 and drawn["blue"] > 1000
    try:
        page.wait_for_timeout(1500)  # the robots leave their kick-off places
        assert dashboard.http.post("/api/match/pause").status_code == 200
        page.wait_for_function("window.__maps.state() === 'paused'")
        assert dashboard.http.post("/api/match/reset").status_code == 200
        page.wait_for_function("window.__maps.state() === 'resetting'", timeout=5_000)
        # Still paused, the page comes back to paused with the kick-off (the simulator's truth)
        # where it draws our robots, and says nothing is wrong with vision.
        page.wait_for_function("window.__maps.state() === 'paused'", timeout=5_000)
        expect(page.get_by_test_id("vision-status")).to_have_attribute("data-ok", "true")
        truth = dashboard.console.loop.sim.truth().home  # type: ignore[union-attr]
        shown = count(page)
        assert shown["yellow"] > drawn["yellow"] * 0.6 and shown["blue"] > drawn["blue"] * 0.6
        for real in truth:
            page.wait_for_function(
                f"(() => {{ const p = window.__maps.robotPoint({real.id}), q ="
                f" window.__maps.pagePoint({real.x_m}, {real.y_m});"
                " return p && q && Math.hypot(p[0] - q[0], p[1] - q[1]) < 4; })()",
                timeout=5_000,
            )
        page.screenshot(path=str(artifacts / "dashboard-reset-while-paused.png"))
        assert dashboard.http.post("/api/match/start").status_code == 200
        page.wait_for_function("window.__maps.state() === 'running'", timeout=10_000)
        page.wait_for_timeout(300)
        assert count(page)["yellow"] > drawn["yellow"] * 0.6
    finally:
        dashboard.http.post("/api/match/start")
    assert errors == []


def test_a_lost_stream_dims_the_view_with_the_last_frames_age(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    cut = {"now": False}
    routes: list[WebSocketRoute] = []

    def through(ws: WebSocketRoute) -> None:
        if cut["now"]:
            ws.close()
        else:
            routes.append(ws)
            ws.connect_to_server()

    page, errors = open_page("about:blank")
    page.route_web_socket("**/ws/live", through)
    page.goto(f"{dashboard.url}/?token={TOKEN}")
    expect(page.get_by_test_id("connection")).to_have_text("live", timeout=20_000)
    page.wait_for_function("window.__maps && window.__maps.frames > 5", timeout=20_000)
    page.get_by_test_id("overlay-toggle-kick_to").uncheck()
    page.wait_for_timeout(300)
    live = count(page)
    cut["now"] = True
    for ws in routes:
        ws.close()
    page.wait_for_function("window.__maps.state() === 'disconnected'", timeout=5_000)
    page.wait_for_timeout(1500)
    gone = count(page)
    band = count(page, top_band(page))
    assert gone["mean"] < live["mean"] * 0.75  # dimmed
    assert band["disconnected"] > band["total"] * 0.4
    expect(page.get_by_test_id("loop-rate")).to_contain_text("no frame for", timeout=3_000)
    page.screenshot(path=str(artifacts / "dashboard-disconnected.png"))
    cut["now"] = False  # the page reconnects by itself
    expect(page.get_by_test_id("connection")).to_have_text("live", timeout=10_000)
    page.wait_for_function("window.__maps.state() !== 'disconnected'", timeout=5_000)
    # The browser logs the refused reconnects itself; nothing else may fail.
    assert [e for e in errors if "WebSocket" not in e] == []

"""The dashboard's smaller promises: a refusal's message goes once a later change is accepted, an
empty preset name is refused with a word, "Reset all" can be undone, the keyboard starts, pauses,
steps the heat map and shows its help, the robots panel has a row per robot and numbered
opponents, the colour bar names the layer, and /docs works with nothing but the console."""

from __future__ import annotations

import re
from pathlib import Path

from playwright.sync_api import Page, Route, expect

from tests.console.servers import TOKEN
from tests.web.conftest import Dashboard, Opener


def open_live(open_page: Opener, dashboard: Dashboard) -> tuple[Page, list[str]]:
    page, errors = open_page(f"{dashboard.url}/?token={TOKEN}")
    expect(page.get_by_test_id("connection")).to_have_text("live", timeout=20_000)
    page.wait_for_function("window.__maps && window.__maps.frames > 5", timeout=20_000)
    return page, errors


def values(dashboard: Dashboard) -> dict[str, float]:
    return {p["name"]: p["value"] for p in dashboard.http.get("/api/params").json()["params"]}


def set_number(page: Page, name: str, value: float) -> None:
    number = page.get_by_test_id(f"param-{name}").locator("input[type=number]")
    number.fill(str(value))
    number.press("Enter")


def hold_first_put(page: Page) -> list[Route]:
    """Hold the page's first PUT of the weights (the caller answers it with ``continue_``);
    every other request goes through."""
    held: list[Route] = []

    def route_it(route: Route) -> None:
        if route.request.method == "PUT" and not held:
            held.append(route)
        else:
            route.continue_()

    page.route("**/api/params", route_it)
    return held


def wait_held(page: Page, held: list[Route]) -> None:
    for _ in range(100):
        if held:
            return
        page.wait_for_timeout(50)
    raise AssertionError("the change was not sent")


def test_a_refusal_clears_after_a_later_good_change(
    dashboard: Dashboard, open_page: Opener
) -> None:
    page, errors = open_live(open_page, dashboard)
    message = page.get_by_test_id("param-message-base_ramp_height")
    try:
        set_number(page, "base_ramp_height", 500)
        expect(message).to_contain_text("refused")
        set_number(page, "base_corner_height", 30)  # another row, accepted
        expect(page.get_by_test_id("param-base_corner_height")).to_have_class("param changed")
        expect(message).to_be_empty()
        expect(page.get_by_test_id("param-base_ramp_height")).not_to_have_class("param refused")
    finally:
        dashboard.http.post("/api/params/reset")
    assert [e for e in errors if "status of 422" not in e] == []


def test_an_empty_preset_name_is_refused_with_a_message(
    dashboard: Dashboard, open_page: Opener
) -> None:
    page, errors = open_live(open_page, dashboard)
    before = dashboard.http.get("/api/presets").json()["presets"]
    page.get_by_test_id("preset-name").fill("   ")
    page.get_by_test_id("preset-save").click()
    expect(page.get_by_test_id("feedback")).to_contain_text("give it a name")
    expect(page.get_by_test_id("feedback")).to_have_attribute("data-ok", "false")
    assert dashboard.http.get("/api/presets").json()["presets"] == before
    assert errors == []


def test_reset_all_can_be_undone(dashboard: Dashboard, open_page: Opener) -> None:
    page, errors = open_live(open_page, dashboard)
    try:
        set_number(page, "base_ramp_height", 120)
        set_number(page, "kick_opponent_height", 90)
        expect(page.get_by_test_id("param-kick_opponent_height")).to_have_class("param changed")
        page.get_by_test_id("params-reset-all").click()
        expect(page.get_by_test_id("params-undo")).to_be_visible()
        assert values(dashboard)["base_ramp_height"] == 40.0
        page.get_by_test_id("params-undo").click()
        expect(page.get_by_test_id("feedback")).to_contain_text("reset undone")
        now = values(dashboard)
        assert (now["base_ramp_height"], now["kick_opponent_height"]) == (120.0, 90.0)
        expect(page.get_by_test_id("params-undo")).to_be_hidden()
        # Once the log holds the undo (so the polls its stream event asked for have run), the
        # page shows the restored values too: a poll answered before the undo must not win.
        restored = page.get_by_test_id("change-log-entry").filter(
            has_text=re.compile(r"kick_opponent_height \S+ → 90")
        )
        expect(restored).to_have_count(2)  # the edit, then the undo
        for name, value in (("base_ramp_height", "120"), ("kick_opponent_height", "90")):
            number = page.get_by_test_id(f"param-{name}").locator("input[type=number]")
            expect(number).to_have_value(value)
        expect(page.get_by_test_id("change-log-entry").first).to_contain_text("dashboard")
    finally:
        dashboard.http.post("/api/params/reset")
    assert errors == []


def test_a_value_typed_while_another_change_is_answered_is_not_lost(
    dashboard: Dashboard, open_page: Opener
) -> None:
    """The answer to one row's change holds every weight as it was; it must not overwrite a
    number the operator is typing in another row, or that row's change never goes out."""
    page, errors = open_live(open_page, dashboard)
    held = hold_first_put(page)
    try:
        set_number(page, "base_ramp_height", 120)
        wait_held(page, held)  # answered below, once the other row has been typed in
        kick = page.get_by_test_id("param-kick_opponent_height").locator("input[type=number]")
        kick.fill("90")
        held[0].continue_()  # the server takes base_ramp_height; its answer has kick at 60
        expect(page.get_by_test_id("param-base_ramp_height")).to_have_class("param changed")
        expect(kick).to_have_value("90")
        kick.press("Enter")
        expect(page.get_by_test_id("param-kick_opponent_height")).to_have_class("param changed")
        assert values(dashboard)["kick_opponent_height"] == 90.0
    finally:
        page.unroute("**/api/params")
        dashboard.http.post("/api/params/reset")
    assert errors == []


def test_a_value_typed_in_the_same_row_while_its_last_change_is_answered_is_kept(
    dashboard: Dashboard, open_page: Opener
) -> None:
    """A value entered, then another typed in the same row's box: the first one's answer arrives
    while the operator types. It must not put the first value back in the box, or the typed
    change never goes out and the server keeps the first value."""
    page, errors = open_live(open_page, dashboard)
    held = hold_first_put(page)
    try:
        set_number(page, "attack_robot_radius_m", 1.2)
        wait_held(page, held)
        number = page.get_by_test_id("param-attack_robot_radius_m").locator("input[type=number]")
        number.fill("1.5")
        held[0].continue_()  # the server takes 1.2 and says so while 1.5 sits in the box
        for _ in range(100):
            if values(dashboard)["attack_robot_radius_m"] == 1.2:
                break
            page.wait_for_timeout(50)
        page.wait_for_timeout(200)  # the page handles the answer
        expect(number).to_have_value("1.5")
        number.press("Enter")
        expect(page.get_by_test_id("param-attack_robot_radius_m")).to_have_class("param changed")
        for _ in range(100):
            if values(dashboard)["attack_robot_radius_m"] == 1.5:
                break
            page.wait_for_timeout(50)
        assert values(dashboard)["attack_robot_radius_m"] == 1.5
        expect(number).to_have_value("1.5")
    finally:
        page.unroute("**/api/params")
        dashboard.http.post("/api/params/reset")
    assert errors == []


def test_shortcuts_pause_start_step_the_heat_map_and_show_help(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    page, errors = open_live(open_page, dashboard)
    page.get_by_text("Overlays", exact=True).click()  # its tab (the saved layout may show another)
    page.get_by_test_id("overlay-kind").select_option("action_selection")
    page.get_by_test_id("overlay-add").click()
    # Adding a layer does not take the heat map away from the one the operator chose.
    expect(page.get_by_test_id("colour-bar-name")).to_have_text("kick_to")
    page.locator("body").click(position={"x": 5, "y": 5})  # focus off the select
    try:
        page.keyboard.press("p")
        expect(page.get_by_test_id("run-state")).to_have_text("paused")
        page.keyboard.press("s")
        expect(page.get_by_test_id("run-state")).to_have_text("running")
        page.keyboard.press("o")
        expect(page.get_by_test_id("colour-bar-name")).to_have_text("action_selection")
        expect(page.get_by_test_id("overlay-active-action_selection")).to_be_checked()
        page.keyboard.press("?")
        expect(page.get_by_test_id("help")).to_be_visible()
        expect(page.get_by_test_id("help")).to_contain_text("next overlay")
        page.screenshot(path=str(artifacts / "dashboard-help.png"))
        page.keyboard.press("Escape")  # closes the sheet (and, as everywhere, halts)
        expect(page.get_by_test_id("help")).to_be_hidden()
    finally:
        dashboard.http.post("/api/match/start")
    assert errors == []


def test_robots_panel_lists_every_robot_and_numbers_the_opponents(
    dashboard: Dashboard, open_page: Opener
) -> None:
    page, errors = open_live(open_page, dashboard)
    state = dashboard.http.get("/api/state").json()
    page.get_by_text("Robots", exact=True).click()  # its tab
    for robot in state["world"]["home"]:
        row = page.get_by_test_id(f"robot-row-{robot['id']}")
        expect(row).to_be_visible()
        expect(page.get_by_test_id(f"robot-role-{robot['id']}")).to_have_text(robot["role"])
        command = page.get_by_test_id(f"robot-command-{robot['id']}").inner_text()
        assert command in {"goto", "kick", "halt"}
        assert page.get_by_test_id(f"robot-radio-{robot['id']}").inner_text().startswith(command)
    for n in range(1, len(state["world"]["opponents"]) + 1):
        expect(page.get_by_test_id(f"opponent-row-{n}")).to_be_visible()
    try:
        dashboard.http.post("/api/match/halt")
        robot = state["world"]["home"][0]["id"]
        expect(page.get_by_test_id(f"robot-radio-{robot}")).to_have_text("HALT_ALL")
    finally:
        dashboard.http.post("/api/match/start")
    assert errors == []


def test_swagger_ui_works_with_nothing_but_the_console(
    dashboard: Dashboard, open_page: Opener
) -> None:
    page, errors = open_page("about:blank")
    elsewhere: list[str] = []

    def only_the_console(route: Route) -> None:
        if route.request.url.startswith(dashboard.url):
            route.continue_()
        else:
            elsewhere.append(route.request.url)
            route.abort()

    page.route("**/*", only_the_console)
    page.goto(f"{dashboard.url}/docs")
    expect(page.locator(".swagger-ui .info .title")).to_contain_text("MAPS Console", timeout=15_000)
    expect(page.locator(".opblock-summary-path").first).to_be_visible()
    assert elsewhere == []
    assert errors == []


def test_a_layer_with_no_data_for_its_robot_says_so(
    dashboard: Dashboard, open_page: Opener
) -> None:
    page, errors = open_live(open_page, dashboard)
    home = dashboard.http.get("/api/state").json()["world"]["home"]
    goalie = next(r["id"] for r in home if r["role"] == "goalie")
    key = f"defend_goto/{goalie}"  # the goalie has no defend field: it guards the goal
    page.get_by_text("Overlays", exact=True).click()  # its tab (the saved layout may show another)
    page.get_by_test_id("overlay-kind").select_option("defend_goto")
    page.get_by_test_id("overlay-robot").select_option(str(goalie))
    page.get_by_test_id("overlay-add").click()
    page.get_by_test_id(f"overlay-active-{key}").check()
    expect(page.get_by_test_id("colour-bar-name")).to_have_text(key)
    expect(page.get_by_test_id("no-data")).to_be_visible(timeout=5_000)
    expect(page.get_by_test_id("no-data")).to_contain_text("no data for this robot")
    expect(page.get_by_test_id(f"overlay-range-{key}")).to_have_text("no data for this robot")
    page.get_by_test_id("overlay-active-kick_to").check()
    expect(page.get_by_test_id("no-data")).to_be_hidden()
    assert errors == []

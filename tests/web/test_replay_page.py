"""The replay page in Chromium: open a recording from the list in review mode, seek on the
timeline, step a frame, jump to the goal, change a weight and see the A/B overlay; during a live
match, instant replay is one key away and live one more."""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from playwright.sync_api import Page, expect

from server.console.app import create_app
from server.console.settings import ConsoleSettings
from server.recording.library import Library
from tests.console.servers import TOKEN, ServerThread
from tests.replay.conftest import Recorded, recorded  # noqa: F401  (the recording fixture)
from tests.web.conftest import Dashboard, Opener

TICK_NS = 16_666_667
PANEL_T = "Number(document.querySelector('[data-testid=replay-panel]').dataset.t)"


@pytest.fixture(scope="module")
def review(recorded: Recorded) -> Iterator[str]:  # noqa: F811
    settings = ConsoleSettings(token=TOKEN, viser_port=-1)
    with ServerThread(create_app(settings, review=Library(recorded.path.parent))) as server:
        yield server.base_url


def _seq(page: Page) -> int:
    return int(page.get_by_test_id("replay-panel").get_attribute("data-seq") or -1)


def _t(page: Page) -> int:
    return int(page.get_by_test_id("replay-panel").get_attribute("data-t") or -1)


def _wait_seq(page: Page, want: int) -> None:
    page.wait_for_function(
        f"document.querySelector('[data-testid=replay-panel]').dataset.seq === '{want}'"
    )


def test_open_seek_step_jump_to_the_goal_and_see_what_if(
    review: str,
    recorded: Recorded,  # noqa: F811
    open_page: Opener,
    artifacts: Path,
) -> None:
    name = recorded.path.name
    ticks = recorded.published
    page, errors = open_page(f"{review}/?token={TOKEN}")
    row = page.get_by_test_id(f"replay-row-{name}")
    expect(row).to_contain_text("finished")
    expect(row).to_contain_text("1–0")
    page.get_by_test_id(f"replay-open-{name}").click()
    _wait_seq(page, ticks[0].seq)
    expect(page.get_by_test_id("connection")).to_have_text("replay")

    # Seek: a click in the middle of the timeline lands on the tick there.
    timeline = page.get_by_test_id("replay-timeline")
    start_ns, end_ns = (
        int(timeline.get_attribute("data-start") or 0),
        int(timeline.get_attribute("data-end") or 0),
    )
    assert int(timeline.get_attribute("data-markers") or 0) >= 6
    timeline.scroll_into_view_if_needed()
    box = timeline.bounding_box()
    assert box is not None
    page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    middle = start_ns + (end_ns - start_ns) // 2
    page.wait_for_function(f"Math.abs({PANEL_T} - {middle}) < 0.02 * {end_ns - start_ns}")
    # The link holds the recording and the time (written 200 ms after the cursor settles).
    page.wait_for_url(re.compile(f"rec={re.escape(name)}"))

    # Step one frame forward with the arrow key, and back with the button.
    here = _seq(page)
    page.keyboard.press("ArrowRight")
    _wait_seq(page, here + 1)
    page.get_by_test_id("replay-step-back").click()
    _wait_seq(page, here)

    # Jump to the goal.
    page.get_by_test_id("replay-event-kind").select_option("goal_for")
    page.get_by_test_id("replay-prev-event").click()  # none earlier, maybe: then next
    page.get_by_test_id("replay-next-event").click()
    events = httpx.get(f"{review}/api/recordings/{name}/events").json()["events"]
    goal = next(e for e in events if e["kind"] == "goal_for")
    page.wait_for_function(f"Math.abs({PANEL_T} - {goal['t_ns']}) <= {TICK_NS}")
    page.screenshot(path=str(artifacts / "replay-goal.png"))

    # What-if: a moment where a changed weight changes a robot (asked of the API first), opened
    # by its link, re-planned from the page: the A/B overlay marks the same robots.
    body = {"params": {"kick_opponent_height": 300.0}}
    answer = httpx.post(f"{review}/api/recordings/{name}/whatif", json=body).json()
    moment = answer["frames"][len(answer["frames"]) // 2]
    page.goto(f"{review}/?token={TOKEN}&rec={name}&t={moment['t_ns']}")
    _wait_seq(page, moment["seq"])
    page.get_by_test_id("whatif-param").select_option("kick_opponent_height")
    page.get_by_test_id("whatif-value").fill("300")
    page.get_by_test_id("whatif-run").click()
    overlay = page.get_by_test_id("whatif-overlay")
    expect(overlay).to_be_visible()
    expect(overlay).to_have_attribute("data-changed", ",".join(map(str, moment["changed_robots"])))
    expect(page.get_by_test_id("whatif-result")).to_contain_text("change")
    page.screenshot(path=str(artifacts / "replay-whatif-ab.png"))
    page.get_by_test_id("whatif-range").click()
    expect(page.get_by_test_id("whatif-result")).to_contain_text("% of")
    fraction = float(page.get_by_test_id("whatif-result").get_attribute("data-fraction") or -1)
    assert fraction == pytest.approx(answer["changed_fraction"])

    # Play at 16x to the end: the cursor moves forward and the page keeps up.
    before = _t(page)
    page.get_by_test_id("replay-speed").select_option("16")
    page.keyboard.press("l")
    page.wait_for_function(f"{PANEL_T} > {before + 10 * TICK_NS}")
    page.keyboard.press("k")
    assert not [e for e in errors if "503" not in e], errors


def test_instant_replay_is_one_key_away_and_live_one_more(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    page, errors = open_page(f"{dashboard.url}/?token={TOKEN}")
    expect(page.get_by_test_id("connection")).to_have_text("live")
    page.wait_for_timeout(1500)  # a second and a half of the match in the backlog
    page.keyboard.press("i")
    panel = page.get_by_test_id("replay-panel")
    expect(panel).to_have_attribute("data-open", "live")
    expect(page.get_by_test_id("connection")).to_have_text("replay")
    page.wait_for_function("document.querySelector('[data-testid=replay-panel]').dataset.seq")
    page.screenshot(path=str(artifacts / "replay-instant.png"))
    newest_in_backlog = dashboard.console.loop.seq
    page.keyboard.press("i")
    expect(page.get_by_test_id("connection")).to_have_text("live")
    expect(panel).not_to_have_attribute("data-open", "live")
    # Back on the live frames: the page shows a tick newer than any the backlog held (however
    # slowly a loaded machine draws, which a bound on the lag would measure instead).
    page.wait_for_function(
        "Number(document.querySelector('[data-testid=frame-seq]').textContent)"
        f" > {newest_in_backlog}"
    )
    assert not errors, json.dumps(errors)


def _hover(page: Page, x_m: float, y_m: float) -> None:
    point = page.evaluate(f"window.__maps.pagePoint({x_m}, {y_m})")
    page.mouse.move(point[0], point[1])


def _probe_seq(page: Page, want: int) -> None:
    page.wait_for_function(
        f"document.querySelector('[data-testid=probe-tick]')?.dataset.seq === '{want}'",
        timeout=10_000,
    )


def test_the_probe_reads_the_replayed_tick_by_element(
    review: str,
    recorded: Recorded,  # noqa: F811
    open_page: Opener,
) -> None:
    """Hovering in replay shows the replayed tick's field by element, as the loop had it for
    that tick (review mode has no live tick at all), and follows a step to the next tick."""
    name = recorded.path.name
    moment = next(t for t in recorded.published[320:] if t.fields and t.fields.kick_to)
    after = recorded.published[recorded.published.index(moment) + 1]
    page, errors = open_page(f"{review}/?token={TOKEN}&rec={name}&t={moment.t_ns}")
    _wait_seq(page, moment.seq)
    for live in (moment, after):
        assert live.fields is not None
        assert live.fields.kick_to is not None
        ball = live.world.ball
        assert ball is not None
        iy, ix = live.world.field.cell_of(ball.x_m, ball.y_m)
        _hover(page, *live.world.field.centre_of(iy, ix))
        _probe_seq(page, live.seq)
        cell = page.get_by_test_id("probe-cell")
        assert (cell.get_attribute("data-iy"), cell.get_attribute("data-ix")) == (str(iy), str(ix))
        total = round(float(live.fields.kick_to.total[iy, ix]), 4)
        assert (
            float(page.get_by_test_id("probe-total").get_attribute("data-value") or "nan") == total
        )
        for element, grid in live.fields.kick_to.elements:
            shown = page.get_by_test_id(f"probe-element-{element}").get_attribute("data-value")
            assert float(shown or "nan") == round(float(grid[iy, ix]), 4), element
        page.keyboard.press("ArrowRight")  # the next tick: the probe follows it
    assert not [e for e in errors if "503" not in e], errors  # review mode: no live routes


def test_in_instant_replay_the_probe_reads_the_replayed_tick_not_the_live_one(
    dashboard: Dashboard, open_page: Opener
) -> None:
    page, errors = open_page(f"{dashboard.url}/?token={TOKEN}")
    expect(page.get_by_test_id("connection")).to_have_text("live")
    page.wait_for_function("window.__maps && window.__maps.frames > 5", timeout=20_000)
    page.keyboard.press("i")
    page.wait_for_function("document.querySelector('[data-testid=replay-panel]').dataset.seq")
    # Instant replay opens at the start of the last 30 s, which in a long session holds what
    # earlier tests did to the shared match (halts, resets: ticks with no kick_to field to
    # probe); this test's own stretch of the match is near the timeline's end.
    timeline = page.get_by_test_id("replay-timeline")
    box = timeline.bounding_box()
    assert box is not None
    timeline.click(position={"x": box["width"] * 0.9, "y": box["height"] / 2})
    page.keyboard.press("ArrowLeft")  # a step pauses the replay; the live match runs on
    expect(page.get_by_test_id("replay-play")).to_have_attribute("data-playing", "false")
    # The step has landed when the frame shown is the one at the server's cursor (a frame sent
    # while it still played can arrive after the pause, however long a fixed wait is).
    page.wait_for_function(
        "(p => p.dataset.cursor !== undefined && p.dataset.t === p.dataset.cursor)"
        "(document.querySelector('[data-testid=replay-panel]'))",
        timeout=20_000,
    )
    seq = _seq(page)
    _hover(page, 0.0, 0.0)
    _probe_seq(page, seq)
    assert dashboard.console.loop.seq > seq + 30  # the live tick is another one
    page.keyboard.press("i")
    expect(page.get_by_test_id("connection")).to_have_text("live")
    assert not errors, json.dumps(errors)

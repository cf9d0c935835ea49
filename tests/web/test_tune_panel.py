"""The tuning panel in a real browser against a real console: started with the token, its table
fills in trial by trial, the held-out verdict against the defaults follows, the best is saved as
a preset the dashboard lists; bad input is refused naming the field; no token, no start."""

from __future__ import annotations

from pathlib import Path

import pytest
from playwright.sync_api import expect

from tests.console.servers import TOKEN
from tests.web.conftest import Dashboard, Opener

pytestmark = pytest.mark.slow


def test_a_tune_started_from_the_panel_fills_its_table_and_saves_a_preset(
    dashboard: Dashboard, open_page: Opener, artifacts: Path
) -> None:
    page, errors = open_page(f"{dashboard.url}/tune?token={TOKEN}")
    expect(page.get_by_test_id("tune-state")).to_have_attribute("data-state", "idle")
    page.get_by_test_id("tune-params").fill("clear_path_height")
    page.get_by_test_id("tune-budget").fill("3")
    page.get_by_test_id("tune-sessions").fill("1")
    page.get_by_test_id("tune-minutes").fill("0.08")
    page.get_by_test_id("tune-objective").select_option("result")
    page.get_by_test_id("tune-holdout-seeds").fill("2")
    page.get_by_test_id("tune-top").fill("2")
    page.get_by_test_id("tune-start").click()
    rows = page.get_by_test_id("tune-trials").locator("tr")
    expect(rows.first).to_be_visible(timeout=120_000)  # the first trial, before the last
    expect(page.get_by_test_id("tune-state")).to_have_attribute(
        "data-state", "done", timeout=180_000
    )
    expect(rows).to_have_count(3)
    expect(page.get_by_test_id("tune-best")).to_contain_text("saved as preset tune-console")
    # The verdict: the defaults and the two re-scored trials, as the status has them.
    status = dashboard.http.get("/api/tune").json()
    assert status["objective"] == "result" and len(status["holdout_seeds"]) == 2
    held = page.get_by_test_id("tune-holdout").locator("tbody tr")
    expect(held).to_have_count(3)
    defaults = status["defaults"]
    expect(page.get_by_test_id("tune-holdout-defaults")).to_contain_text(
        f"{defaults['holdout_objective']:.3f}"
    )
    for entry in status["holdout"]:
        vs = entry["vs_defaults"]
        worse = vs["ci_high"] is not None and vs["ci_high"] < 0
        words = (
            "beyond the noise"
            if vs["beats"]
            else ("worse beyond the noise" if worse else "within the noise")
        )
        row = page.get_by_test_id(f"tune-holdout-{entry['trial']}")
        expect(row).to_contain_text(f"{vs['diff']:.3f}")
        expect(row).to_contain_text(words)
    best = status["best"]
    verdict = page.get_by_test_id("tune-verdict")
    expect(verdict).to_contain_text(f"best: trial {best['trial']}")
    expect(verdict).to_have_attribute("data-beats", str(best["vs_defaults"]["beats"]).lower())
    page.screenshot(path=str(artifacts / "tune-panel.png"))
    presets = dashboard.http.get("/api/presets").json()["presets"]
    assert "tune-console" in presets
    loaded = dashboard.http.post("/api/presets/tune-console/load")
    assert loaded.status_code == 200, loaded.text
    assert errors == []


def test_a_bad_tune_from_the_panel_names_the_field(dashboard: Dashboard, open_page: Opener) -> None:
    page, _ = open_page(f"{dashboard.url}/tune?token={TOKEN}")
    expect(page.get_by_test_id("tune-state")).not_to_have_attribute("data-state", "running")
    page.get_by_test_id("tune-holdout-seeds").fill("1")
    page.get_by_test_id("tune-start").click()
    expect(page.get_by_test_id("tune-refused")).to_contain_text(
        "not started: holdout: Input should be greater than or equal to 2"
    )
    assert dashboard.http.get("/api/tune").json()["state"] != "running"


def test_without_the_token_the_panel_cannot_start_a_tune(
    dashboard: Dashboard, open_page: Opener
) -> None:
    page, _ = open_page(f"{dashboard.url}/tune")
    page.evaluate("sessionStorage.clear()")
    page.reload()
    expect(page.get_by_test_id("tune-start")).to_be_disabled()
    anonymous = dashboard.http.post("/api/tune", json={}, headers={"Authorization": ""})
    assert anonymous.status_code == 401

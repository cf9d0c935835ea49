"""The calibration routes on the real app: the camera image and its overlay, sampling colours,
the four-point homography, apply and save; the token guards every change, bad input is a 422."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from fastapi.testclient import TestClient

from server.console.app import create_app
from server.console.runtime import Console
from server.console.settings import ConsoleSettings
from server.vision.calibration import load_calibration
from tests.console.servers import TOKEN

CHANGES = ("/samples", "/homography", "/apply", "/save")


@pytest.fixture(scope="module")
def calibrations(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("calibrations")


@pytest.fixture(scope="module")
def client(calibrations: Path) -> Iterator[TestClient]:
    settings = ConsoleSettings(
        token=TOKEN,
        record=None,
        presets=calibrations / "presets",
        calibrations=calibrations,
        viser_port=-1,
    )
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as test_client:
        deadline = time.monotonic() + 20
        while not test_client.get("/api/calibration").json()["has_frame"]:
            assert time.monotonic() < deadline, "the loop never produced a camera frame"
            time.sleep(0.05)
        yield test_client


def console_of(client: TestClient) -> Console:
    console: Console = client.app.state.console  # type: ignore[attr-defined]
    return console


def image(client: TestClient, **query: Any) -> np.ndarray:
    response = client.get("/api/calibration/frame", params=query)
    assert response.status_code == 200, response.text
    decoded = cv2.imdecode(np.frombuffer(response.content, np.uint8), cv2.IMREAD_COLOR)
    assert decoded is not None
    return decoded


def test_frame_is_the_camera_image_and_overlay_paints_vision_classes(client: TestClient) -> None:
    info = client.get("/api/calibration").json()
    w, h = info["image_size"]
    raw = image(client)
    assert raw.shape == (h, w, 3)
    assert raw.std() > 10  # a real picture, not a blank
    assert image(client, format="jpeg").shape == (h, w, 3)
    overlay = image(client, overlay="true")
    for colour in info["classes"]:
        exact = np.all(overlay == np.array(colour["bgr"], np.uint8), axis=-1).sum()
        if colour["name"] in ("yellow", "blue"):  # five robots of each team in view
            assert exact > 100, colour["name"]
        if not colour["blob"]:  # the carpet and lines are not what vision searches
            assert exact == 0, colour["name"]
    assert client.get("/api/calibration/frame", params={"format": "gif"}).status_code == 422


@pytest.mark.parametrize("path", CHANGES)
def test_changes_need_the_token(client: TestClient, path: str) -> None:
    response = client.post(f"/api/calibration{path}", json={})
    assert response.status_code == 401
    wrong = {"Authorization": "Bearer not-the-token"}
    assert client.post(f"/api/calibration{path}", json={}, headers=wrong).status_code == 401


@pytest.mark.parametrize(
    ("path", "body", "named"),
    [
        ("/samples", {"class_name": "yellow", "bgr": [[0, 200, 210]] * 3}, "bgr"),
        ("/samples", {"class_name": "Bad Name", "bgr": [[0, 200, 210]] * 5}, "class_name"),
        ("/samples", {"class_name": "yellow", "bgr": [[0, 300, 210]] * 5}, "bgr"),
        ("/samples", {"class_name": "yellow", "bgr": [[1, 2, 3]] * 5}, "too dark"),
        ("/homography", {"points": [{"px": [1, 1], "field_m": [0, 0]}] * 3}, "points"),
        (
            "/homography",
            {"points": [{"px": [10 * i, 10 * i], "field_m": [i, 0.5 * i]} for i in range(4)]},
            "one line",
        ),
        (
            "/homography",
            {"points": [{"px": [5000, 1], "field_m": [0, 0]}] * 4},
            "outside the 780x580 image",
        ),
        ("/apply", {"calibration": {"version": 1}}, "missing 'image_size'"),
        ("/save", {"name": "../escape"}, "name"),
    ],
)
def test_bad_input_is_a_422_naming_the_problem(
    client: TestClient, auth: dict[str, str], path: str, body: dict[str, Any], named: str
) -> None:
    response = client.post(f"/api/calibration{path}", json=body, headers=auth)
    assert response.status_code == 422, response.text
    data = response.json()
    assert named in (data.get("message") or data["detail"])


def test_apply_refuses_a_calibration_for_another_camera(
    client: TestClient, auth: dict[str, str]
) -> None:
    other = client.get("/api/calibration").json()["calibration"]
    other["image_size"] = [640, 480]
    response = client.post("/api/calibration/apply", json={"calibration": other}, headers=auth)
    assert response.status_code == 422
    assert "780x580" in response.json()["detail"]


def test_samples_change_the_profile_vision_uses(client: TestClient, auth: dict[str, str]) -> None:
    loop = console_of(client).loop
    before = loop.calibration
    sampled = [[10, 180 + i % 20, 200 + i % 30] for i in range(40)]
    dry = client.post(
        "/api/calibration/samples",
        json={"class_name": "yellow", "bgr": sampled, "apply": False},
        headers=auth,
    )
    assert dry.status_code == 200
    assert loop.calibration is before
    response = client.post(
        "/api/calibration/samples", json={"class_name": "yellow", "bgr": sampled}, headers=auth
    )
    assert response.status_code == 200
    yellow = next(c for c in loop.calibration.profile.classes if c.name == "yellow")
    assert yellow.bgr != next(c for c in before.profile.classes if c.name == "yellow").bgr
    median = tuple(round(float(v)) for v in np.median(np.array(sampled), axis=0))
    assert yellow.bgr == median  # the samples' median colour is the class's nominal one
    assert loop.pipeline.finder.profile == loop.calibration.profile
    restore = client.post(
        "/api/calibration/apply", json={"calibration": before.to_json()}, headers=auth
    )
    assert restore.status_code == 200
    assert loop.calibration.profile == before.profile


def test_four_points_fit_the_true_homography_and_save_loads_back(
    client: TestClient, auth: dict[str, str], calibrations: Path
) -> None:
    loop = console_of(client).loop
    truth = loop.calibration
    field_m = np.array([[-1.37, 0.7625], [-1.37, -0.7625], [1.37, -0.7625], [1.37, 0.7625]])
    rng = np.random.default_rng(7)
    clicked = truth.field_to_px(field_m) + rng.uniform(-0.5, 0.5, (4, 2))  # clicks are not exact
    points = [{"px": list(p), "field_m": list(f)} for p, f in zip(clicked, field_m, strict=True)]
    response = client.post(
        "/api/calibration/homography", json={"points": points, "apply": True}, headers=auth
    )
    assert response.status_code == 200, response.text
    fitted = response.json()
    assert fitted["applied"] and len(fitted["residuals_m"]) == 4
    assert fitted["error_m"] < 1e-6  # four points: an exact fit
    grid = np.array([[u, v] for u in range(0, 780, 97) for v in range(0, 580, 71)], float)
    worst_m = np.abs(loop.calibration.px_to_field(grid) - truth.px_to_field(grid)).max()
    assert worst_m < 0.01  # half-pixel clicks: within a centimetre all over the field
    saved = client.post("/api/calibration/save", json={"name": "carpet-1"}, headers=auth)
    assert saved.status_code == 200
    assert saved.json()["file"].endswith("carpet-1.json")
    loaded = load_calibration(calibrations / "carpet-1.json")
    assert np.allclose(loaded.H_field_from_px, loop.calibration.H_field_from_px)
    assert loaded.profile == loop.calibration.profile
    assert "carpet-1" in client.get("/api/calibration").json()["saved"]

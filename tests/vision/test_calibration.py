"""Calibration: homographies from clicked points, parallax and distortion, the JSON file."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from server.sim.camera import CameraSpec, SimCamera
from server.vision.calibration import (
    Calibration,
    CalibrationError,
    homography_from_points,
    load_calibration,
    save_calibration,
)

DISTORTED = SimCamera(CameraSpec(distortion=(-0.15, 0.04, 0.001, -0.001, 0.0), yaw_rad=0.03))
FIELD_POINTS = np.array(
    [[-1.37, -0.7625], [1.37, -0.7625], [1.37, 0.7625], [-1.37, 0.7625], [0, 0], [0, 0.25]]
)


def test_homography_from_clicked_field_points_recovers_the_camera() -> None:
    truth = SimCamera().calibration()
    clicked = truth.field_to_px(FIELD_POINTS)
    H, rms_m = homography_from_points(clicked, FIELD_POINTS)
    assert rms_m < 1e-6
    fitted = Calibration(truth.image_size, H)
    probe = np.array([[100.0, 80.0], [700.0, 500.0], [390.0, 290.0]])
    np.testing.assert_allclose(fitted.px_to_field(probe), truth.px_to_field(probe), atol=1e-6)


def test_homography_with_intrinsics_undistorts_the_clicks_first() -> None:
    truth = DISTORTED.calibration()
    xs, ys = np.meshgrid(np.linspace(-1.37, 1.37, 7), np.linspace(-0.76, 0.76, 5))
    field = np.c_[xs.ravel(), ys.ravel()]
    clicked = truth.field_to_px(field)  # where the points appear in the bent image
    K, d = truth.camera_matrix, truth.dist_coeffs
    H, rms_m = homography_from_points(clicked, field, camera_matrix=K, dist_coeffs=d)
    assert rms_m < 1e-5
    fitted = Calibration(truth.image_size, H, K, d)
    np.testing.assert_allclose(fitted.px_to_field(clicked), field, atol=1e-5)
    _, rms_ignoring = homography_from_points(clicked, field)
    assert rms_ignoring > 0.005  # ignoring the lens leaves centimetres of error


@settings(max_examples=60, deadline=None)
@given(x=st.floats(-1.3, 1.3), y=st.floats(-0.7, 0.7), height=st.sampled_from([0.0, 0.02135, 0.12]))
def test_field_to_pixels_and_back_is_the_identity(x: float, y: float, height: float) -> None:
    cal = DISTORTED.calibration()
    px = cal.field_to_px(np.array([[x, y]]), height)
    np.testing.assert_allclose(cal.px_to_field(px, height), [[x, y]], atol=1e-6)


def test_parallax_moves_a_robot_top_outward_from_the_lens() -> None:
    cal = SimCamera().calibration()
    near_edge = np.array([[1.2, 0.6]])
    ground, top = cal.field_to_px(near_edge, 0.0), cal.field_to_px(near_edge, 0.12)
    centre = cal.field_to_px(np.array([[0.0, 0.0]]))
    assert np.linalg.norm(top - centre) > np.linalg.norm(ground - centre) + 5  # pixels
    # Reading the top as if it were on the carpet would be centimetres off.
    assert np.linalg.norm(cal.px_to_field(top, 0.0) - near_edge) > 0.05


@pytest.mark.parametrize(
    ("points_px", "points_m", "message"),
    [
        ([[0, 0], [1, 0], [0, 1]], [[0, 0], [1, 0], [0, 1]], "at least 4 points"),
        ([[0, 0], [1, 1], [2, 2], [3, 3]], [[0, 0], [1, 0], [0, 1], [1, 1]], "on one line"),
        ([[0, 0], [1, 0], [0, 1], [1, 1]], [[0, 0], [1, 0], [0, 1]], "3 field points"),
        ([[0, 0], [1, 0], [0, 1], [1, np.nan]], [[0, 0], [1, 0], [0, 1], [1, 1]], "finite"),
    ],
)
def test_bad_point_sets_are_refused(points_px: object, points_m: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        homography_from_points(points_px, points_m)  # type: ignore[arg-type]


def test_save_and_load_round_trip(tmp_path: Path) -> None:
    cal = DISTORTED.calibration()
    path = tmp_path / "camera.json"
    save_calibration(cal, path)
    data = json.loads(path.read_text())
    assert data["version"] == 1 and data["image_size"] == [780, 580]
    loaded = load_calibration(path)
    probe = np.array([[10.0, 20.0], [500.0, 400.0]])
    np.testing.assert_allclose(loaded.px_to_field(probe, 0.12), cal.px_to_field(probe, 0.12))
    assert loaded.profile == cal.profile and loaded.markers == cal.markers


def test_the_minimal_design_form_loads(tmp_path: Path) -> None:
    path = tmp_path / "minimal.json"
    H = SimCamera().calibration().H_field_from_px.tolist()
    path.write_text(json.dumps({"image_size": [780, 580], "homography": H}))
    cal = load_calibration(path)
    assert cal.camera_position_m is None and cal.camera_matrix is None


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{not json", "malformed JSON at line 1"),
        ("[1, 2]", "must be a JSON object"),
        ('{"image_size": [780, 580]}', "missing 'homography'"),
        ('{"image_size": [780, 580], "homography": [[1, 0], [0, 1]]}', "shape \\[3, 3\\]"),
        ('{"image_size": [780, 580], "homography": [[0,0,0],[0,0,0],[0,0,0]]}', "singular"),
        (
            '{"version": 2, "image_size": [780, 580], "homography": [[1,0,0],[0,1,0],[0,0,1]]}',
            "version 2",
        ),
        ('{"image_size": [0, 580], "homography": [[1,0,0],[0,1,0],[0,0,1]]}', "image_size"),
        (
            '{"image_size": [780, 580], "homography": [[1,0,0],[0,1,0],[0,0,1]], '
            '"camera_matrix": [[1,0,0],[0,1,0],[0,0,1]]}',
            "come together",
        ),
    ],
)
def test_broken_calibration_files_give_one_clear_error(
    tmp_path: Path, content: str, message: str
) -> None:
    path = tmp_path / "broken.json"
    path.write_text(content)
    with pytest.raises(CalibrationError, match=message) as caught:
        load_calibration(path)
    assert str(path) in str(caught.value)


def test_a_missing_calibration_file_names_the_file(tmp_path: Path) -> None:
    with pytest.raises(CalibrationError, match="cannot read"):
        load_calibration(tmp_path / "nope.json")

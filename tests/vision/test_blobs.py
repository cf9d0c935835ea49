"""Blob finding: the sparse-scan fast path against the full-frame pass, and both against
OpenCV's connected components on the same class image."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from server.sim.camera import DIM_CORNER_LIGHT, CameraSpec, SimCamera
from server.vision.blobs import BlobFinder, Blobs
from server.vision.classify import classify_image
from server.vision.profile import build_lut, default_profile
from tests.vision.scenes import close_quarters, truth

PROFILE = default_profile()


def _table(blobs: Blobs) -> np.ndarray:
    rows = np.c_[blobs.class_id, blobs.area_px, blobs.cx_px, blobs.cy_px]
    return rows[np.lexsort(rows.T[::-1])]


@pytest.mark.parametrize(("size", "step"), [((780, 580), 2), ((780, 580), 3), ((1280, 1024), 4)])
def test_sparse_scan_finds_the_same_blobs_as_the_full_frame_pass(
    size: tuple[int, int], step: int
) -> None:
    camera = SimCamera(CameraSpec(width_px=size[0], height_px=size[1], lighting=DIM_CORNER_LIGHT))
    rng = np.random.default_rng(step)
    full, fast = (
        BlobFinder(PROFILE, step=1, min_area_px=20),
        BlobFinder(PROFILE, step=step, min_area_px=20),
    )
    for world in (truth(1.0), close_quarters(rng), truth(7.5)):
        frame = camera.render(world, rng)
        reference, found = full.find(frame), fast.find(frame)
        assert len(reference) >= 15  # 5 home x 2 markers + 5 opponents (+ the ball if in view)
        np.testing.assert_allclose(_table(found), _table(reference))
        assert found.fine_px < frame.shape[0] * frame.shape[1] / 4


def test_blob_statistics_match_opencv_connected_components() -> None:
    camera = SimCamera()
    rng = np.random.default_rng(3)
    frame = camera.render(truth(2.0), rng)
    classes = classify_image(frame, PROFILE, build_lut(PROFILE, blobs_only=True))
    found = BlobFinder(PROFILE, step=1, min_area_px=1).find(frame)
    for class_id in np.unique(classes[classes > 0]).tolist():
        mask = (classes == class_id).astype(np.uint8)
        n, _, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=4)
        expected = np.c_[stats[1:, cv2.CC_STAT_AREA], centroids[1:]]
        ours = found.class_id == class_id
        got = np.c_[found.area_px[ours], found.cx_px[ours], found.cy_px[ours]]
        order = lambda a: a[np.lexsort(a.T[::-1])]  # noqa: E731
        np.testing.assert_allclose(order(got), order(expected.astype(float)), atol=1e-9)
        assert n - 1 == int(ours.sum())


def test_a_disc_measures_as_a_round_blob_of_its_area() -> None:
    frame = np.zeros((120, 160, 3), dtype=np.uint8)
    frame[:] = (40, 140, 40)
    cv2.circle(frame, (70 * 16 + 5, 50 * 16 + 9), 12 * 16, (0, 120, 255), -1, cv2.LINE_8, 4)
    blobs = BlobFinder(PROFILE, step=3).find(frame)
    assert len(blobs) == 1
    assert blobs.class_id[0] == PROFILE.class_id("orange")
    assert blobs.area_px[0] == pytest.approx(np.pi * 12**2, rel=0.06)
    assert (blobs.cx_px[0], blobs.cy_px[0]) == pytest.approx((70 + 5 / 16, 50 + 9 / 16), abs=0.1)
    assert blobs.elongation[0] < 1.1


def test_a_frame_full_of_blob_colour_falls_back_to_the_full_pass() -> None:
    frame = np.zeros((64, 64, 3), dtype=np.uint8)
    frame[:] = (0, 120, 255)  # all ball colour: the sparse scan covers it all
    blobs = BlobFinder(PROFILE, step=2).find(frame)
    assert len(blobs) == 1 and blobs.area_px[0] == 64 * 64
    assert blobs.fine_px == 64 * 64


def test_overflowing_the_run_table_is_reported_not_raised() -> None:
    frame = np.zeros((40, 40, 3), dtype=np.uint8)
    frame[:, ::2] = (0, 120, 255)  # one run every other pixel: 800 runs
    blobs = BlobFinder(PROFILE, step=1, min_area_px=1, max_runs=100).find(frame)
    assert blobs.runs_overflow

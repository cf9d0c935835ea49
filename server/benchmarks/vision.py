"""``maps-console bench vision``: the full vision pipeline per frame on one core.

Each case times classification, blobs and identification (not image decoding) on a frame the
simulator's camera rendered at that size (5 home robots, 5 opponents, the ball; uneven light,
noise), beside a memory copy of the same frame in the same process. Extras give the plain
full-frame pass (the reference path), a naive OpenCV pipeline (HSV conversion, then a
threshold and a labelling pass per colour) and the whole per-frame call with tracking.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import cv2
import numpy as np

from server.benchmarks.harness import Case, median_us
from server.sim.camera import CameraSpec, SimCamera
from server.vision.blobs import BlobFinder
from server.vision.pipeline import VisionPipeline
from server.world import Ball, HomeRobot, Opponent, Role, WorldState

SIZES_AND_TARGETS_US = (((780, 580), 600.0), ((1280, 1024), 1500.0), ((2448, 2048), 8900.0))
RATIO_TARGET = 10.0
NAIVE_HSV_RANGES = (  # orange, yellow, blue, pink in OpenCV's 0-180 hue
    ((5, 150, 80), (20, 255, 255)),
    ((25, 150, 80), (35, 255, 255)),
    ((100, 150, 80), (125, 255, 255)),
    ((150, 80, 80), (175, 255, 255)),
)


def _world() -> WorldState:
    home = tuple(
        HomeRobot(i, -1.1 + 0.45 * i, 0.35 * math.sin(i), 0.7 * i, role)
        for i, role in enumerate(Role)
    )
    opponents = tuple(Opponent(1.1 - 0.45 * i, -0.55 + 0.1 * i) for i in range(5))
    return WorldState(Ball(0.3, 0.55), home, opponents)


def _naive_opencv(frame: np.ndarray) -> int:
    """The obvious OpenCV way: convert, then threshold and label once per colour."""
    hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
    found = 0
    for low, high in NAIVE_HSV_RANGES:
        mask = cv2.inRange(hsv, low, high)
        n, _, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=4)
        found += int(np.count_nonzero(stats[1:, cv2.CC_STAT_AREA] >= 20)) if n > 1 else 0
    return found


def cases(quick: bool) -> list[Case]:
    timing = {"min_time_s": 0.05, "repeat": 3} if quick else {"min_time_s": 0.5, "repeat": 9}
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)  # one core: numba's kernels are serial; keep OpenCV serial too
    try:
        return [
            case for size, target in SIZES_AND_TARGETS_US for case in _cases(size, target, timing)
        ]
    finally:
        cv2.setNumThreads(threads)


def _cases(size: tuple[int, int], target_us: float, timing: dict[str, float]) -> list[Case]:
    w, h = size
    camera = SimCamera(CameraSpec(width_px=w, height_px=h))
    world = _world()
    frame = camera.render(world, np.random.default_rng(0))
    pipeline = VisionPipeline(camera.calibration(), initial=world)
    detections = pipeline.detect(frame)
    dst = np.empty_like(frame)

    def time_it(fn: Callable[[], object]) -> float:
        return median_us(fn, min_time_s=float(timing["min_time_s"]), repeat=int(timing["repeat"]))

    copy_us = time_it(lambda: np.copyto(dst, frame))
    pipeline_us = time_it(lambda: pipeline.detect(frame))
    full = BlobFinder(camera.calibration().profile, step=1)
    full_us = time_it(lambda: pipeline.identifier.identify(full.raw(frame)))
    naive_us = time_it(lambda: _naive_opencv(frame))
    clock = iter(range(16_666_667, 1 << 62, 16_666_667))
    process_us = time_it(lambda: pipeline.process(frame, next(clock)))
    name = f"vision {w}x{h}"
    extra = {
        "pixels": w * h,
        "ratio_target": RATIO_TARGET,
        "meets_ratio_target": pipeline_us / copy_us <= RATIO_TARGET,
        "threads": 1,
        "scan_step": pipeline.step,
        "objects_found": detections.seen,
        "full_frame_pass_us": round(full_us, 1),
        "naive_opencv_us": round(naive_us, 1),
        "naive_over_ours": round(naive_us / pipeline_us, 1),
    }
    return [
        Case(
            f"{name} pipeline", pipeline_us, "memory copy of the frame", copy_us, target_us, extra
        ),
        Case(
            f"{name} process (with tracking)",
            process_us,
            "memory copy of the frame",
            copy_us,
            None,
            {"pixels": w * h, "threads": 1},
        ),
    ]

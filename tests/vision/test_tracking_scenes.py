"""Tracking on rendered frames (the issue's targets): no identity swaps in a 5-minute game,
30 % of frames dropped, a 2 s outage. The game is rendered at 30 fps (9000 frames) rather than
60 to keep the suite quick; robots then move twice as far between frames, a harder case."""

from __future__ import annotations

import math

import numpy as np
import pytest

from server.sim.camera import UNEVEN_LIGHT, CameraSpec, SimCamera
from server.vision.pipeline import VisionPipeline
from server.vision.tracking import FrameStatus
from server.world import WorldState
from tests.vision.scenes import truth

CAMERA = SimCamera(CameraSpec(lighting=UNEVEN_LIGHT))


def _errors_m(seen: WorldState, real: WorldState) -> list[float]:
    """Tracking error of every object (home robots by id, opponents by nearest)."""
    errors = []
    for robot in seen.home:
        twin = real.robot(robot.id)
        assert twin is not None
        errors.append(math.hypot(robot.x_m - twin.x_m, robot.y_m - twin.y_m))
    for opp in seen.opponents:
        errors.append(min(math.hypot(opp.x_m - o.x_m, opp.y_m - o.y_m) for o in real.opponents))
    if seen.ball is not None and real.ball is not None:
        errors.append(math.hypot(seen.ball.x_m - real.ball.x_m, seen.ball.y_m - real.ball.y_m))
    return errors


def _swapped(seen: WorldState, real: WorldState) -> int:
    """Home robots whose tracked id is not the id of the robot nearest to them."""
    swaps = 0
    for robot in seen.home:
        nearest = min(real.home, key=lambda r: math.hypot(r.x_m - robot.x_m, r.y_m - robot.y_m))
        swaps += nearest.id != robot.id
    return swaps


def _placed(seen: WorldState, real: WorldState) -> float:
    """The worst distance from a tracked home robot to the nearest real one (ids aside)."""
    return max(min(math.hypot(r.x_m - s.x_m, r.y_m - s.y_m) for r in real.home) for s in seen.home)


def _complete(world: WorldState) -> bool:
    return len(world.home) == 5 and len(world.opponents) == 5 and world.ball is not None


@pytest.mark.slow
def test_five_minute_game_has_no_identity_swaps() -> None:
    fps = 30
    rng = np.random.default_rng(5)
    pipeline = VisionPipeline(CAMERA.calibration(), initial=truth(0.0))
    swaps = incomplete = 0
    closest_pass_m = math.inf
    for i in range(5 * 60 * fps):
        real = truth(i / fps)
        result = pipeline.process(CAMERA.render(real, rng), real.t_ns)
        swaps += _swapped(result.world, real)
        incomplete += not _complete(result.world)
        a, b = real.robot(0), real.robot(3)
        assert a is not None and b is not None
        closest_pass_m = min(closest_pass_m, math.hypot(a.x_m - b.x_m, a.y_m - b.y_m))
    assert swaps == 0
    assert incomplete == 0
    assert closest_pass_m < 0.185  # robots 0 and 3 did pass side by side


def test_thirty_percent_of_frames_dropped() -> None:
    rng = np.random.default_rng(8)
    pipeline = VisionPipeline(CAMERA.calibration(), initial=truth(0.0))
    errors: list[float] = []
    kept = 0
    for i in range(900):
        if i > 0 and rng.random() < 0.3:
            continue  # the frame never reaches vision
        kept += 1
        real = truth(i / 60)
        result = pipeline.process(CAMERA.render(real, rng), real.t_ns)
        assert _complete(result.world), f"lost an object at frame {i}"
        assert _swapped(result.world, real) == 0
        errors.extend(_errors_m(result.world, real))
    assert 0.6 * 900 < kept < 0.8 * 900
    assert float(np.percentile(errors, 99)) <= 0.015


@pytest.mark.parametrize(
    ("blank", "speed"), [("black frames", 0.05), ("no frames", 0.05), ("black frames", 1.0)]
)
def test_two_second_outage_goes_stale_then_recovers_within_five_frames(
    blank: str, speed: float
) -> None:
    # At full speed robots travel 2 m during the outage, so which identical robot is which is
    # unknowable afterwards: there only presence and position are checked. At a slow restart
    # (a few cm/s) identity is checked too.
    rng = np.random.default_rng(9)
    pipeline = VisionPipeline(CAMERA.calibration(), initial=truth(0.0, speed=speed))
    black = np.zeros((580, 780, 3), dtype=np.uint8)
    fps, outage = 60, (60, 180)  # frames 60..179 are the outage: 2 s
    stale_ages: list[int] = []
    for i in range(240):
        real = truth(i / fps, speed=speed)
        if outage[0] <= i < outage[1]:
            if blank == "no frames":
                continue
            result = pipeline.process(black, real.t_ns)
            assert result.error is None and result.detections.seen == 0
            if i - outage[0] < 55:  # the first ~0.9 s: still reported, getting older
                assert _complete(result.world)
                stale_ages.append(min(r.age_ns for r in result.world.home))
            elif i - outage[0] > 65:  # after 1 s unseen: gone
                assert result.world.home == () and result.world.ball is None
            continue
        result = pipeline.process(CAMERA.render(real, rng), real.t_ns)
        if i >= outage[1]:
            fresh = i - outage[1] + 1
            if fresh >= 5:
                assert _complete(result.world)
                assert all(r.age_ns == 0 for r in result.world.home)
                if speed < 1.0:
                    assert _swapped(result.world, real) == 0
                    assert max(_errors_m(result.world, real)) < 0.01
                else:
                    assert _placed(result.world, real) < 0.01
        else:
            assert _complete(result.world)
    if blank == "black frames":
        assert stale_ages == sorted(stale_ages) and stale_ages[-1] > 800_000_000


def test_bad_frames_are_reported_in_the_result_never_raised() -> None:
    pipeline = VisionPipeline(CAMERA.calibration(), initial=truth(0.0))
    rng = np.random.default_rng(2)
    good = CAMERA.render(truth(0.0), rng)
    assert pipeline.process(good, 0).ok
    bad_frames = {
        "no frame": None,
        "image array": "not an image",
        "8-bit": good.astype(np.float32),
        "BGR colour image": good[:, :, 0],
        "(h, w, 3)": np.dstack([good, good[:, :, :1]]),
        "640x480 but the calibration is for 780x580": np.zeros((480, 640, 3), np.uint8),
    }
    for k, (message, frame) in enumerate(bad_frames.items(), start=1):
        result = pipeline.process(frame, k * 16_000_000)
        assert result.error is not None and message in result.error
        assert result.status is FrameStatus.COASTED
        assert len(result.world.home) == 5  # still tracked, just older
    later = pipeline.process(CAMERA.render(truth(0.2), rng), 200_000_000)
    assert later.ok and later.status is FrameStatus.TRACKED
    assert all(r.age_ns == 0 for r in later.world.home)
    again = pipeline.process(good, 200_000_000)
    assert again.status is FrameStatus.IGNORED and again.error is not None
    assert "not after" in again.error
    assert pipeline.process(good, -5).status is FrameStatus.IGNORED

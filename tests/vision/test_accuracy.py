"""Accuracy on rendered frames (the issue's targets): detection rate >= 99 %, position RMS
<= 1 cm for robots, ball and opponents at 780x580, heading RMS <= 5 degrees; over several
seeds, lightings, lens distortion and a packed scene with the ball against robots."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from server.sim.camera import (
    DIM_CORNER_LIGHT,
    EVEN_LIGHT,
    UNEVEN_LIGHT,
    CameraSpec,
    Lighting,
    SimCamera,
)
from server.vision.identify import Detections, Sighting
from server.vision.pipeline import VisionPipeline
from server.world import WorldState
from tests.vision.scenes import close_quarters, truth

MATCH_M = 0.03
BARREL = (-0.15, 0.04, 0.0, 0.0, 0.0)


@dataclass
class Score:
    errors_m: dict[str, list[float]] = field(
        default_factory=lambda: {"home": [], "opp": [], "ball": []}
    )
    heading_deg: list[float] = field(default_factory=list)
    missed: dict[str, int] = field(
        default_factory=lambda: {"home": 0, "opp": 0, "ball": 0, "heading": 0}
    )
    spurious: int = 0
    found_partial: int = 0

    def rate(self, kind: str) -> float:
        found = len(self.errors_m[kind]) if kind != "heading" else len(self.heading_deg)
        found += self.found_partial if kind == "ball" else 0
        return found / (found + self.missed[kind])

    def rms_m(self, kind: str) -> float:
        return float(np.sqrt(np.mean(np.square(self.errors_m[kind]))))

    def add(
        self,
        world: WorldState,
        seen: Detections,
        *,
        ball_in_view: bool = True,
        ball_whole: bool = True,
    ) -> None:
        for kind, objects, sightings in (
            ("home", world.home, seen.home),
            ("opp", world.opponents, seen.opponents),
        ):
            unused = list(sightings)
            for obj in objects:
                s = _nearest(unused, obj.x_m, obj.y_m)
                if s is None:
                    self.missed[kind] += 1
                    continue
                unused.remove(s)
                self.errors_m[kind].append(math.hypot(s.x_m - obj.x_m, s.y_m - obj.y_m))
                if kind == "home":
                    if math.isnan(s.theta_rad):
                        self.missed["heading"] += 1
                    else:
                        turn = math.remainder(s.theta_rad - obj.theta_rad, math.tau)  # type: ignore[attr-defined]
                        self.heading_deg.append(math.degrees(turn))
            self.spurious += len(unused)
        if world.ball is not None and ball_in_view:
            best = _nearest(list(seen.balls[:1]), world.ball.x_m, world.ball.y_m)
            if best is None:
                self.missed["ball"] += 1
            elif ball_whole:
                self.errors_m["ball"].append(
                    math.hypot(best.x_m - world.ball.x_m, best.y_m - world.ball.y_m)
                )
            else:
                self.found_partial += 1


def _nearest(sightings: list[Sighting], x: float, y: float) -> Sighting | None:
    if not sightings:
        return None
    best = min(sightings, key=lambda s: math.hypot(s.x_m - x, s.y_m - y))
    return best if math.hypot(best.x_m - x, best.y_m - y) <= MATCH_M else None


def _assert_targets(score: Score) -> None:
    for kind in ("home", "opp", "ball", "heading"):
        assert score.rate(kind) >= 0.99, (kind, score.missed)
    for kind in ("home", "opp", "ball"):
        assert score.rms_m(kind) <= 0.01, kind
    assert float(np.sqrt(np.mean(np.square(score.heading_deg)))) <= 5.0
    assert score.spurious == 0


@pytest.mark.parametrize(
    "lighting", [EVEN_LIGHT, UNEVEN_LIGHT, DIM_CORNER_LIGHT], ids=["even", "uneven", "dim-corner"]
)
@pytest.mark.parametrize("distortion", [None, BARREL], ids=["ideal-lens", "barrel-lens"])
def test_scripted_game_meets_the_accuracy_targets(
    lighting: Lighting, distortion: tuple[float, ...] | None
) -> None:
    camera = SimCamera(CameraSpec(lighting=lighting, distortion=distortion))
    pipeline = VisionPipeline(camera.calibration())
    score = Score()
    for seed in (11, 12):
        rng = np.random.default_rng(seed)
        for i in range(30):
            world = truth(seed * 3.7 + i * 0.11)  # scattered over the scene's cycle
            score.add(world, pipeline.detect(camera.render(world, rng)))
    _assert_targets(score)


@pytest.mark.parametrize("lighting", [UNEVEN_LIGHT, DIM_CORNER_LIGHT], ids=["uneven", "dim-corner"])
def test_packed_robots_and_a_ball_against_them(lighting: Lighting) -> None:
    camera = SimCamera(CameraSpec(lighting=lighting))
    pipeline = VisionPipeline(camera.calibration())
    rng = np.random.default_rng(21)
    score = Score()
    hidden = 0
    for _ in range(40):
        world = close_quarters(rng)
        # Seen from the lens, a ball against a robot near the edge is partly behind the robot's
        # body (parallax): it must be found when at least half in view, and is held to the
        # position target when wholly in view (a half ball's centroid is off by design).
        visible = _ball_visible_fraction(camera, world)
        hidden += visible < 0.5
        score.add(
            world,
            pipeline.detect(camera.render(world, rng)),
            ball_in_view=visible >= 0.5,
            ball_whole=visible >= 0.9,
        )
    assert hidden <= 15 and len(score.errors_m["ball"]) >= 15  # the scene tests something
    _assert_targets(score)


def _ball_visible_fraction(camera: SimCamera, world: WorldState) -> float:
    orange = np.array((0, 120, 255))

    def orange_px(image: np.ndarray) -> int:
        return int((np.abs(image.astype(int) - orange).sum(axis=2) < 90).sum())

    alone = camera.render_clean(WorldState(world.ball, (), ()))
    return orange_px(camera.render_clean(world)) / max(1, orange_px(alone))


def test_higher_resolution_is_at_least_as_accurate() -> None:
    camera = SimCamera(CameraSpec(width_px=1280, height_px=1024, view_m=3.2))
    pipeline = VisionPipeline(camera.calibration())
    rng = np.random.default_rng(31)
    score = Score()
    for i in range(8):
        world = truth(1.3 * i)
        score.add(world, pipeline.detect(camera.render(world, rng)))
    _assert_targets(score)
    assert score.rms_m("home") <= 0.005

"""The simulator's camera: frames to the marker spec, seeded noise, uneven light, and a
calibration that puts every marker where it is drawn."""

from __future__ import annotations

import numpy as np
import pytest

from server.sim.camera import EVEN_LIGHT, CameraSpec, Lighting, SimCamera
from server.vision.profile import default_profile
from server.world import WorldState
from tests.vision.scenes import truth


def test_the_same_seed_gives_the_same_frame_and_another_seed_other_noise() -> None:
    camera = SimCamera()
    world = truth(1.0)
    a = camera.render(world, np.random.default_rng(1))
    b = camera.render(world, np.random.default_rng(1))
    c = camera.render(world, np.random.default_rng(2))
    assert a.shape == (580, 780, 3) and a.dtype == np.uint8
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_each_frame_shows_the_world_it_is_given() -> None:
    camera = SimCamera(CameraSpec(width_px=160, height_px=120))
    still = camera.render(truth(0.0), np.random.default_rng(2))
    later = camera.render(truth(0.5), np.random.default_rng(2))
    assert still.shape == later.shape == (120, 160, 3)
    assert not np.array_equal(still, later)  # the robots moved: so did the pixels
    np.testing.assert_array_equal(still, camera.render(truth(0.0), np.random.default_rng(2)))


def test_noise_has_the_asked_spread_and_no_bias() -> None:
    clean_spec = CameraSpec(lighting=EVEN_LIGHT, noise_sigma=0.0)
    noisy = SimCamera(CameraSpec(lighting=EVEN_LIGHT, noise_sigma=3.0))
    world = WorldState(None, ())
    diff = noisy.render(world, np.random.default_rng(3)).astype(float)
    diff -= SimCamera(clean_spec).render(world, np.random.default_rng(3))
    patch = diff[200:380, 200:580]  # carpet: far from 0 and 255, so nothing saturates
    assert abs(patch.mean()) < 0.1
    assert patch.std() == pytest.approx(3.0, rel=0.1)


def test_uneven_light_darkens_one_side_and_the_corners() -> None:
    camera = SimCamera(CameraSpec(lighting=Lighting(1.0, (0.4, 0.0), 0.4), noise_sigma=0.0))
    frame = camera.render(WorldState(None, ()), np.random.default_rng(0)).astype(float)
    green = frame[:, :, 1]
    assert green[290, 100] < green[290, 390] * 0.9  # the dim side
    assert green[140, 100] < green[290, 100]  # towards the corner: the vignette


def test_markers_are_drawn_in_the_nominal_colours_where_the_calibration_says() -> None:
    camera = SimCamera(CameraSpec(distortion=None, yaw_rad=0.1, lens_xy_m=(0.1, -0.05)))
    world = truth(2.0)
    clean = camera.render_clean(world)
    cal = camera.calibration()
    colours = {c.name: c.bgr for c in default_profile().classes}
    top = cal.markers.robot_height_m
    for robot in world.home:
        ((u, v),) = np.rint(cal.field_to_px(np.array([[robot.x_m, robot.y_m]]), top)).astype(int)
        assert tuple(clean[v, u]) == colours["yellow"]
    for opp in world.opponents:
        ((u, v),) = np.rint(cal.field_to_px(np.array([[opp.x_m, opp.y_m]]), top)).astype(int)
        assert tuple(clean[v, u]) == colours["blue"]
    assert world.ball is not None
    ((u, v),) = np.rint(
        cal.field_to_px(np.array([[world.ball.x_m, world.ball.y_m]]), 0.02135)
    ).astype(int)
    assert tuple(clean[v, u]) == colours["orange"]


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ({"width_px": 4}, "out of range"),
        ({"lens_height_m": 0.2}, "well above"),
        ({"distortion": (0.1,)}, "4 or 5"),
    ],
)
def test_bad_camera_specs_are_refused(spec: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        CameraSpec(**spec)  # type: ignore[arg-type]

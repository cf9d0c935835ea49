"""Colour classification: the default profile on nominal colours under uneven light, the
lookup table against the rule it encodes, and profiles built from clicked samples."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from server.vision.classify import classify_image
from server.vision.profile import (
    ColourClass,
    ColourProfile,
    build_lut,
    classify_colours,
    default_profile,
    profile_from_samples,
)

PROFILE = default_profile()
LUT = build_lut(PROFILE)
NOMINAL = {c.name: c.bgr for c in PROFILE.classes}


@settings(max_examples=200, deadline=None)
@given(
    name=st.sampled_from(sorted(NOMINAL)),
    gain=st.floats(0.5, 1.15),
    noise=st.lists(st.integers(-4, 4), min_size=3, max_size=3),
)
def test_nominal_colours_classify_under_uneven_light_and_noise(
    name: str, gain: float, noise: list[int]
) -> None:
    bgr = np.clip(np.array(NOMINAL[name]) * gain + np.array(noise), 0, 255).astype(np.uint8)
    frame = np.broadcast_to(bgr, (2, 2, 3)).copy()
    assert (classify_image(frame, PROFILE, LUT) == PROFILE.class_id(name)).all()


def test_dark_and_grey_pixels_are_unclassified() -> None:
    frame = np.array([[[20, 20, 20], [32, 32, 32], [90, 90, 90]]], dtype=np.uint8)
    classes = classify_image(frame, PROFILE, LUT)
    assert classes[0, 0] == 0 and classes[0, 1] == 0  # shadows and robot bodies
    assert classes[0, 2] == 0  # grey is too dark to be white


def test_lookup_table_matches_the_rule_on_every_quantised_cell_centre() -> None:
    rng = np.random.default_rng(0)
    pixels = rng.integers(0, 256, size=(20000, 3))
    step = 256 >> PROFILE.bits
    centres = (pixels // step) * step + step / 2
    expected = classify_colours(PROFILE, centres)
    got = classify_image(pixels.astype(np.uint8).reshape(1, -1, 3), PROFILE, LUT)[0]
    np.testing.assert_array_equal(got, expected)


def test_blobs_only_table_keeps_only_blob_classes() -> None:
    blob_lut = build_lut(PROFILE, blobs_only=True)
    blob_ids = {i + 1 for i, c in enumerate(PROFILE.classes) if c.blob}
    assert set(np.unique(blob_lut).tolist()) == blob_ids | {0}
    same = np.isin(LUT, list(blob_ids))
    np.testing.assert_array_equal(blob_lut[same], LUT[same])


def test_profile_from_samples_learns_a_camera_with_a_colour_cast() -> None:
    # A camera whose white balance is off: blue strong, red weak. The default table loses
    # the yellow marker; sampling it gives a profile that finds it again.
    rng = np.random.default_rng(1)
    cast = np.array([1.25, 1.0, 0.7])
    yellow = np.clip(np.array(NOMINAL["yellow"]) * cast + [40, 0, 0], 0, 255)
    samples = np.clip(yellow * rng.uniform(0.6, 1.1, (60, 1)) + rng.normal(0, 2, (60, 3)), 0, 255)
    frame = samples.astype(np.uint8).reshape(1, -1, 3)
    yellow_id = PROFILE.class_id("yellow")
    assert (classify_image(frame, PROFILE) == yellow_id).mean() < 0.5
    learned = profile_from_samples({"yellow": samples[:30]})
    assert (classify_image(frame[:, 30:], learned) == learned.class_id("yellow")).mean() > 0.95
    # The other classes are untouched.
    assert (
        learned.classes[learned.class_id("pink") - 1]
        == PROFILE.classes[PROFILE.class_id("pink") - 1]
    )


def test_profile_json_round_trip() -> None:
    learned = profile_from_samples({"teal": [[200, 180, 20]] * 4 + [[190, 170, 25]] * 4})
    assert ColourProfile.from_json(learned.to_json()) == learned
    assert learned.classes[-1].name == "teal"


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        ({"classes": "x"}, "classes must be a list"),
        ({"classes": [{"name": "a", "bgr": [0, 0, 300], "max_angle_deg": 5}]}, "bgr must be"),
        ({"classes": [{"name": "a", "bgr": [0, 0, 200]}]}, "lacks 'max_angle_deg'"),
        ({"classes": [{"name": "a", "bgr": [0, 0, 200], "max_angle_deg": 5}], "bits": 9}, "bits"),
        ({"classes": []}, "at least one class"),
    ],
)
def test_bad_profiles_name_the_problem(bad: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ColourProfile.from_json(bad)


def test_too_few_or_bad_samples_are_refused() -> None:
    with pytest.raises(ValueError, match="at least 5 samples"):
        profile_from_samples({"yellow": [[0, 200, 200]] * 3})
    with pytest.raises(ValueError, match="in \\[0, 255\\]"):
        profile_from_samples({"yellow": [[0, 200, 999]] * 6})
    with pytest.raises(ValueError, match="too dark"):
        profile_from_samples({"yellow": [[1, 2, 3]] * 6})


def test_colour_class_validates() -> None:
    with pytest.raises(ValueError, match="min_gain must be less"):
        ColourClass("x", (0, 100, 200), 5.0, min_gain=2.0, max_gain=1.0)

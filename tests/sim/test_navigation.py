"""The compiled navigation kernels equal their plain-Python references on random scenes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from server.sim.navigation import (
    approach_direction,
    approach_direction_reference,
    choose_heading,
    choose_heading_reference,
)

coord = st.floats(-1.3, 1.3)
obstacle = st.tuples(st.floats(-1.4, 1.4), st.floats(-0.8, 0.8), st.floats(0.02, 0.12))


@settings(max_examples=60, deadline=None)
@given(
    start=st.tuples(coord, st.floats(-0.7, 0.7), st.floats(-3.1, 3.1)),
    goal=st.tuples(coord, st.floats(-0.7, 0.7)),
    obstacles=st.lists(obstacle, max_size=10),
)
def test_kernels_match_their_references(
    start: tuple[float, float, float],
    goal: tuple[float, float],
    obstacles: list[tuple[float, float, float]],
) -> None:
    obs = np.array(obstacles, dtype=np.float64).reshape(-1, 3)
    args = (*start, *goal, obs, 0.08, 0.04, 1.37, 0.7625, -2.4, -1.12, 0.4, 0.35)
    # Same choices; the floats may differ in the last bit between LLVM's and libm's maths.
    assert choose_heading(*args) == pytest.approx(choose_heading_reference(*args), abs=1e-9)
    ball_args = (goal[0], goal[1], start[2], 0.126, 0.12, obs, 1.37, 0.7625, 0.085)
    assert approach_direction(*ball_args) == pytest.approx(
        approach_direction_reference(*ball_args), abs=1e-9
    )


def test_a_blocked_straight_line_is_steered_around() -> None:
    obs = np.array([[0.3, 0.0, 0.08]])
    heading, _ = choose_heading(0.0, 0.0, 0.0, 1.0, 0.0, obs, 0.08, 0.04, 1.37, 0.76, 0, 0, 0, 0.35)
    assert abs(heading) > 0.3  # not straight through the robot in the way
    free, _ = choose_heading(
        0.0, 0.0, 0.0, 1.0, 0.0, obs[:0], 0.08, 0.04, 1.37, 0.76, 0, 0, 0, 0.35
    )
    assert abs(free) < 1e-9

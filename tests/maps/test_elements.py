"""Each construction element on its own (paper §3.4, Figures 2-5)."""

from __future__ import annotations

import numpy as np

from server.field import FieldSpec
from server.maps import elements as el
from server.maps.params import DEFAULT_PARAMS
from server.world import Role

SPEC = FieldSpec()


def test_base_field_is_lowest_at_the_opponent_goal_with_raised_corners():
    base = el.base_field(SPEC, DEFAULT_PARAMS)
    goal_iy, _ = SPEC.cell_of(*SPEC.opponent_goal_m)
    iy, ix = np.unravel_index(np.argmin(base), base.shape)
    _, y_m = SPEC.centre_of(int(iy), int(ix))
    assert ix == SPEC.nx - 1 and abs(y_m) < SPEC.goal_width_m / 2  # lowest at the goal mouth
    # A ramp: every column is higher than the next one towards the opponent goal (mid-field row).
    mid = base[SPEC.ny // 2]
    assert np.all(np.diff(mid) < 0)
    # The goal-line corners stand well above the goal mouth on the same column.
    last = base[:, -1]
    assert last[0] > last[goal_iy] + 10 and last[-1] > last[goal_iy] + 10


def test_personal_region_is_a_bounded_peak_or_pit():
    centre = (0.3, -0.2)
    peak = el.personal_region(SPEC, centre, 60.0, 0.3)
    pit = el.personal_region(SPEC, centre, -60.0, 0.3)
    iy, ix = SPEC.cell_of(*centre)
    assert peak[iy, ix] == peak.max() > 40
    assert np.array_equal(pit, -peak)
    x_m, y_m = SPEC.cell_centres()
    far = np.hypot(x_m - centre[0], y_m - centre[1]) >= 0.3
    assert np.all(peak[far] == 0)


def test_wing_masks_keep_the_left_wing_left_and_the_right_wing_right():
    left = el.position_mask(SPEC, Role.LEFT_WING, DEFAULT_PARAMS)
    right = el.position_mask(SPEC, Role.RIGHT_WING, DEFAULT_PARAMS)
    top, bottom = slice(SPEC.ny - 3, SPEC.ny), slice(0, 3)  # +y is the left touch line
    attacking_half = slice(SPEC.nx // 2, SPEC.nx)
    assert left[top, attacking_half].max() == 0 and left[bottom].min() > 0
    assert right[bottom, attacking_half].max() == 0 and right[top].min() > 0
    defender = el.position_mask(SPEC, Role.DEFENDER, DEFAULT_PARAMS)
    assert (
        defender[2:-2, :5].max() == 0
        and defender[:, -3:].min() == DEFAULT_PARAMS.position_mask_height
    )


def test_clear_path_puts_a_plateau_on_the_cells_an_opponent_hides_from_the_ball():
    ball, opponent = (0.0, 0.0), (0.4, 0.0)
    plateau = el.clear_path_to_ball(SPEC, ball, [opponent], 50.0, 0.09)
    behind_iy, behind_ix = SPEC.cell_of(1.0, 0.0)
    front_iy, front_ix = SPEC.cell_of(-0.5, 0.0)
    side_iy, side_ix = SPEC.cell_of(1.0, 0.6)
    assert plateau[behind_iy, behind_ix] == 50.0
    assert plateau[front_iy, front_ix] == 0.0 and plateau[side_iy, side_ix] == 0.0
    assert set(np.unique(plateau)) == {0.0, 50.0}
    # The shadow widens with distance from the ball, like a real shadow.
    near_ix, far_ix = SPEC.cell_of(0.6, 0)[1], SPEC.cell_of(1.3, 0)[1]
    assert (plateau[:, far_ix] > 0).sum() >= (plateau[:, near_ix] > 0).sum()


def test_high_value_continuation_raises_cells_beyond_an_object_along_the_line_of_sight():
    ball = (-0.3, 0.0)
    field = el.personal_region(SPEC, (0.2, 0.0), 60.0, 0.3)  # an opponent peak, nothing else
    added = el.high_value_continuation(field, SPEC, ball, 1.0)
    beyond = SPEC.cell_of(1.2, 0.0)
    before = SPEC.cell_of(-0.8, 0.0)
    aside = SPEC.cell_of(0.2, 0.7)
    assert added[beyond] == field.max()  # the peak's value is carried to the boundary
    assert added[before] == 0.0 and added[aside] == 0.0
    # It never lowers anything: each cell gets at least its own value.
    assert np.all(added >= field)


def test_distance_dish_is_lowest_at_the_focal_point():
    focal = (0.5, 0.3)
    dish = el.distance_from(SPEC, focal, 10.0)
    assert np.unravel_index(np.argmin(dish), dish.shape) == SPEC.cell_of(*focal)
    assert dish.max() > 10.0 * 1.5

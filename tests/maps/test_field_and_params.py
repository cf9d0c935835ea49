"""The field spec's metres<->cells mapping and the parameter schema's validation."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from server.field import FieldSpec
from server.maps.params import (
    DEFAULT_PARAMS,
    PARAM_GROUPS,
    PARAM_NAMES,
    PARAM_SPECS,
    ParamError,
    Params,
    params_schema,
)


@given(
    nx=st.integers(2, 300),
    ny=st.integers(2, 160),
    fx=st.floats(0.0, 1.0, exclude_max=True),
    fy=st.floats(0.0, 1.0, exclude_max=True),
)
def test_world_to_cell_round_trip_lands_within_half_a_cell(nx, ny, fx, fy):
    spec = FieldSpec(nx=nx, ny=ny)
    x_m = -spec.half_length_m + fx * spec.length_m
    y_m = -spec.half_width_m + fy * spec.width_m
    iy, ix = spec.cell_of(x_m, y_m)
    cx, cy = spec.centre_of(iy, ix)
    assert abs(cx - x_m) <= spec.cell_w_m / 2 + 1e-12
    assert abs(cy - y_m) <= spec.cell_h_m / 2 + 1e-12


def test_default_grid_is_30_by_16_over_the_robocup98_field():
    spec = FieldSpec()
    assert spec.shape == (16, 30)
    assert (spec.length_m, spec.width_m, spec.goal_width_m) == (2.74, 1.525, 0.5)
    x_m, y_m = spec.cell_centres()
    assert x_m.shape == y_m.shape == (16, 30)
    assert x_m[0, 0] < 0 and y_m[0, 0] < 0  # [0, 0] is the home-goal, right-touch-line corner
    assert math.isclose(x_m[0, 1] - x_m[0, 0], spec.cell_w_m)


def test_points_outside_the_grid_clamp_to_the_edge_cells():
    spec = FieldSpec()
    assert spec.cell_of(-5.0, -5.0) == (0, 0)
    assert spec.cell_of(5.0, 5.0) == (spec.ny - 1, spec.nx - 1)
    with pytest.raises(IndexError, match="outside"):
        spec.centre_of(spec.ny, 0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"nx": 1}, "field.nx"),
        ({"ny": True}, "field.ny"),
        ({"length_m": float("nan")}, "field.length_m"),
        ({"goal_width_m": 2.0}, "goal_width_m"),
    ],
)
def test_field_spec_rejects_bad_values_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        FieldSpec(**kwargs)


def test_every_parameter_has_a_complete_spec_with_its_default_in_range():
    assert len(PARAM_SPECS) == len(PARAM_NAMES) >= 20
    for spec in PARAM_SPECS:
        assert spec.group in PARAM_GROUPS
        assert spec.min <= spec.default <= spec.max, spec.name
        assert 0 < spec.step <= spec.max - spec.min, spec.name
        assert spec.help and len(spec.help) <= 100, spec.name
        if spec.name.endswith("_m") and not spec.name.endswith("_per_m"):
            assert spec.unit == "m", spec.name
    schema = params_schema()
    assert [entry["name"] for entry in schema] == [spec.name for spec in PARAM_SPECS]
    assert all(entry["value"] == entry["default"] for entry in schema)


def test_updates_are_all_or_nothing_and_name_the_bad_parameter():
    before = DEFAULT_PARAMS
    with pytest.raises(ParamError) as error:
        before.updated({"base_ramp_height": 50.0, "clear_path_height": 1e9})
    assert error.value.name == "clear_path_height"
    assert before.base_ramp_height == 40.0  # nothing applied
    updated = before.updated({"base_ramp_height": 50})
    assert updated.base_ramp_height == 50.0 and isinstance(updated.base_ramp_height, float)
    assert updated.changed() == {"base_ramp_height": 50.0}


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (False, "must be a number"),
        ("3", "must be a number"),
        (float("inf"), "finite"),
        (-1, "outside"),
    ],
)
def test_parameters_reject_non_numbers_non_finite_and_out_of_range(value, message):
    with pytest.raises(ParamError, match=message):
        Params(base_ramp_height=value)


def test_unknown_parameter_is_named():
    with pytest.raises(ParamError, match="no_such_weight: unknown parameter"):
        DEFAULT_PARAMS.updated({"no_such_weight": 1.0})

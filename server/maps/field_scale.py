"""The planner's parameters on any field: which are about robots, which about the field.

The weights are tuned on the RoboCup'98 field (2.74 x 1.525 m, a 30 x 16 grid), and the schema
(``server.maps.params``) gives them in that field's metres. On a bigger field, a league
division's, the distances across the field must grow with it or the team plays a small field's
game in one corner of a large one (a kick of a few centimetres, robots bunched together), while
what is about a robot's body must not (a robot is the same size on any field). So every
parameter has a kind (``PARAM_SCALES``):

- ``ROBOT``: metres of a robot's body or of who is nearer the ball (margins, clearances, the
  goalie's depth, how far in front of its mark a defender stands): kept.
- ``REGION``: a robot-sized region drawn on the grid (an opponent blocking a kick, the shadow
  it casts, two targets' spacing): kept, but never narrower in cells than on the reference grid,
  or a coarse grid loses it between its cell centres.
- ``SPACING``: a distance between robots (the regions that keep robots apart or draw a
  defender to an opponent): times ``spacing_ratio``, how much more room each robot has. A
  league field is bigger but also holds more robots (11 a side on division A's field), so these
  grow less than the field; grown with the field alone, one region would cover several
  opponents and defenders would mark the gaps between them.
- ``FIELD``: a distance across the field (the masks' falloff, the raised corners, the roles'
  hysteresis and the kick penalty, the goal area): times the field's size ratio
  ``field_ratio``. A field with a defence area (a league
  geometry's) takes it as the goal area, grown by a robot's half width.
- ``PER_M``: a cone's steepness (height per metre): divided by the ratio, so that it keeps its
  proportion to the base field's ramp, a height over the field's length.
- ``PER_M2``: a dish's steepness (height per square metre): divided by the ratio squared, so
  that the best distance against the base field's ramp (ramp slope / (2 * dish)) keeps its
  fraction of the field.
- ``NONE``: heights (potential units), gains and switches: kept.

On the reference field the parameters are used as they are (the same object). The derived set
is the planner's working copy: it is not checked against the schema's bounds, which are for
what a person sets on the reference field. docs/planner.md, "League-sized fields".
"""

from __future__ import annotations

import math
from enum import StrEnum
from functools import lru_cache

from server.field import DEFAULT_FIELD, FieldSpec
from server.maps.goalie import ROBOT_HALF_WIDTH_M
from server.maps.params import DEFAULT_PARAMS, PARAM_NAMES, Params


class Scale(StrEnum):
    ROBOT = "robot"
    REGION = "region"
    SPACING = "spacing"
    FIELD = "field"
    PER_M = "per_m"
    PER_M2 = "per_m2"
    NONE = "none"


REFERENCE_FIELD = DEFAULT_FIELD
"""The field the defaults are tuned on."""

PARAM_SCALES: dict[str, Scale] = {
    "base_ramp_height": Scale.NONE,  # already a fraction: its height at the home goal line
    "base_corner_height": Scale.NONE,
    "base_corner_radius_m": Scale.FIELD,
    "kick_opponent_height": Scale.NONE,
    "kick_opponent_radius_m": Scale.REGION,
    "kick_continuation_gain": Scale.NONE,
    "kick_dish_per_m2": Scale.PER_M2,
    "kick_dish_slope_per_m": Scale.PER_M,
    "kick_behind_gain": Scale.NONE,
    "kick_back_height": Scale.NONE,
    "kick_short_height": Scale.NONE,
    "kick_short_radius_m": Scale.FIELD,
    "attack_robot_height": Scale.NONE,
    "attack_robot_radius_m": Scale.SPACING,
    "position_mask_height": Scale.NONE,
    "position_mask_falloff_m": Scale.FIELD,
    "clear_path_height": Scale.NONE,
    "clear_path_radius_m": Scale.REGION,
    "attack_dish_per_m2": Scale.PER_M2,
    "defend_opponent_height": Scale.NONE,
    "defend_opponent_radius_m": Scale.SPACING,
    "defend_home_height": Scale.NONE,
    "defend_home_radius_m": Scale.SPACING,
    "defend_dish_per_m2": Scale.PER_M2,
    "mark_distance_m": Scale.ROBOT,
    "control_gain_margin_m": Scale.ROBOT,
    "control_lose_margin_m": Scale.ROBOT,
    "kicker_hysteresis_m": Scale.ROBOT,
    "target_spacing_m": Scale.REGION,
    "reallocation": Scale.NONE,
    "role_hysteresis_m": Scale.FIELD,
    "kicker_penalty_m": Scale.FIELD,
    "goalie_depth_m": Scale.ROBOT,
    "goal_area_depth_m": Scale.FIELD,
    "goal_area_half_width_m": Scale.FIELD,
}
if set(PARAM_SCALES) != PARAM_NAMES:  # a new parameter must say what it is about
    raise RuntimeError(f"PARAM_SCALES and the schema differ: {set(PARAM_SCALES) ^ PARAM_NAMES}")


def field_ratio(spec: FieldSpec) -> float:
    """How much bigger the field is than the reference field: the square root of the area
    ratio (one number for both axes, since the regions and dishes are round)."""
    return math.sqrt(
        (spec.length_m * spec.width_m) / (REFERENCE_FIELD.length_m * REFERENCE_FIELD.width_m)
    )


LEAGUE_TEAMS: tuple[tuple[float, int], ...] = ((20.0, 5), (75.0, 6), (math.inf, 11))
"""Robots a side by field area (m^2, up to): the '98 field (4.2 m^2) 5, division B (54 m^2) 6,
division A (108 m^2) 11."""


def team_size(spec: FieldSpec) -> int:
    """The robots a side a field of this size holds (``LEAGUE_TEAMS``)."""
    area_m2 = spec.length_m * spec.width_m
    return next(n for up_to_m2, n in LEAGUE_TEAMS if area_m2 <= up_to_m2)


def spacing_ratio(spec: FieldSpec) -> float:
    """How much more room each robot has than on the reference field: the square root of the
    ratio of the areas per robot."""
    return field_ratio(spec) * math.sqrt(team_size(REFERENCE_FIELD) / team_size(spec))


def cell_ratio(spec: FieldSpec) -> float:
    """How much bigger a cell of this grid is than a reference cell (geometric mean of the two
    axes); at least 1."""
    ref = math.sqrt(REFERENCE_FIELD.cell_w_m * REFERENCE_FIELD.cell_h_m)
    return max(1.0, math.sqrt(spec.cell_w_m * spec.cell_h_m) / ref)


def factors(spec: FieldSpec) -> dict[Scale, float]:
    """The factor each kind of parameter is multiplied by on this field."""
    s = field_ratio(spec)
    return {
        Scale.ROBOT: 1.0,
        Scale.REGION: cell_ratio(spec),
        Scale.SPACING: spacing_ratio(spec),
        Scale.FIELD: s,
        Scale.PER_M: 1.0 / s,
        Scale.PER_M2: 1.0 / (s * s),
        Scale.NONE: 1.0,
    }


class FieldParams(Params):
    """A parameter set derived for one field (``field``): the planner's working copy."""

    __slots__ = ("field",)
    field: FieldSpec


def field_params(params: Params, spec: FieldSpec) -> Params:
    """The parameters the planner uses on ``spec``: ``params`` itself when nothing changes
    (the reference field) or when they are already derived for it, else the derived set
    (memoised; the last one found by identity, as a match plans one field with one parameter
    set for many frames)."""
    if isinstance(params, FieldParams):
        if params.field != spec:
            raise ValueError("these parameters were derived for another field")
        return params
    last = _last[0]  # one read: the web thread inspects while the loop plans
    if last[0] is params and last[1] is spec:
        return last[2]
    derived = _derived(params, spec)
    _last[0] = (params, spec, derived)
    return derived


_last: list[tuple[Params | None, FieldSpec | None, Params]] = [(None, None, DEFAULT_PARAMS)]


@lru_cache(maxsize=16)
def _derived(params: Params, spec: FieldSpec) -> Params:
    scale = factors(spec)
    values = {
        name: getattr(params, name) * scale[kind]
        for name, kind in PARAM_SCALES.items()
        if scale[kind] != 1.0
    }
    if spec.has_defence_area:
        # The league's defence area is the goal area; field robots keep their whole body out.
        values["goal_area_depth_m"] = spec.defence_depth_m + ROBOT_HALF_WIDTH_M
        values["goal_area_half_width_m"] = spec.defence_width_m / 2.0 + ROBOT_HALF_WIDTH_M
    if not values:
        return params
    # Not through the constructor: the schema's bounds are for the reference field.
    derived = object.__new__(FieldParams)
    for name in PARAM_SCALES:
        object.__setattr__(derived, name, values.get(name, getattr(params, name)))
    object.__setattr__(derived, "field", spec)
    return derived

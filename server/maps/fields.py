"""The four working fields of MAPS (paper §3.5), each built in the order its Algorithm gives.

Each builder returns a ``WorkingField``: the total, the contribution of every element (so the
dashboard can draw any one of them and a test can assert on it) and the chosen cell. This is the
numpy reference; ``server.maps.fast`` computes the same totals and choices without the parts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from server.field import FieldSpec, Grid64
from server.maps import elements as el
from server.maps.params import Params
from server.world import HomeRobot, WorldState

Point = tuple[float, float]


class FieldKind(StrEnum):
    ACTION_SELECTION = "action_selection"
    KICK_TO = "kick_to"
    ATTACK_GOTO = "attack_goto"
    DEFEND_GOTO = "defend_goto"


@dataclass(frozen=True, slots=True)
class WorkingField:
    kind: FieldKind
    total: Grid64
    elements: tuple[tuple[str, Grid64], ...]
    """(element name, contribution) in the order the Algorithm adds them; they sum to total."""
    chosen: tuple[int, int] | None
    """The selected cell (iy, ix): argmin, or argmax for defence; None for action selection."""


def _add_up(kind: FieldKind, parts: list[tuple[str, Grid64]], pick: str) -> WorkingField:
    total = parts[0][1].copy()
    for _, part in parts[1:]:
        total = total + part
    chosen: tuple[int, int] | None = None
    if pick != "none":
        flat = int(np.argmin(total) if pick == "min" else np.argmax(total))
        chosen = (flat // total.shape[1], flat % total.shape[1])
    return WorkingField(kind, total, tuple(parts), chosen)


def action_selection_field(spec: FieldSpec, ball: Point) -> WorkingField:
    """Action selection: the distance element at the ball (unit slope, so values are metres).
    The field robot with the lowest value is the kicker (see ``server.maps.control``)."""
    return _add_up(
        FieldKind.ACTION_SELECTION,
        [("distance from ball", el.distance_from(spec, ball, 1.0))],
        "none",
    )


def kick_to_field(world: WorldState, ball: Point, params: Params) -> WorkingField:
    """Algorithm 2: set base field; add each opposition robot's personal region; perform high
    value continuation from the ball; add the distance from the ball; select the lowest cell."""
    spec = world.field
    parts: list[tuple[str, Grid64]] = [("base field", el.base_field(spec, params))]
    opponents = [(opp.x_m, opp.y_m) for opp in world.opponents]
    parts.append(
        (
            "opponent regions",
            el.personal_regions(
                spec, opponents, params.kick_opponent_height, params.kick_opponent_radius_m
            ),
        )
    )
    so_far = parts[0][1] + parts[1][1]
    parts.append(
        (
            "high value continuation",
            el.high_value_continuation(so_far, spec, ball, params.kick_continuation_gain),
        )
    )
    parts.append(("distance from ball", el.distance_from(spec, ball, params.kick_dish_slope_per_m)))
    return _add_up(FieldKind.KICK_TO, parts, "min")


def attack_goto_field(
    world: WorldState, ball: Point, focal: HomeRobot, params: Params
) -> WorkingField:
    """Algorithm 3: set base field; add each other robot's personal region; add the focal robot's
    field-position mask; apply clear path to the ball; add the distance from the focal robot;
    select the lowest cell."""
    spec = world.field
    others = _other_home(world, focal) + _opponents(world)
    parts: list[tuple[str, Grid64]] = [
        ("base field", el.base_field(spec, params)),
        (
            "robot regions",
            el.personal_regions(
                spec, others, params.attack_robot_height, params.attack_robot_radius_m
            ),
        ),
        ("position mask", el.position_mask(spec, focal.role, params)),
        (
            "clear path to ball",
            el.clear_path_to_ball(
                spec, ball, others, params.clear_path_height, params.clear_path_radius_m
            ),
        ),
        (
            "distance from robot",
            el.distance_from(spec, (focal.x_m, focal.y_m), params.attack_dish_slope_per_m),
        ),
    ]
    return _add_up(FieldKind.ATTACK_GOTO, parts, "min")


def defend_goto_field(world: WorldState, focal: HomeRobot, params: Params) -> WorkingField:
    """Algorithm 4: set base field; add each opposition robot's personal region; add a large
    negative personal region for each other home robot; add the negative distance from the focal
    robot; select the highest cell (the intercept towards the home goal is taken after).

    The focal robot's own region is left out: with it, a robot marking an opponent would repel
    itself from its own mark and oscillate (docs/planner.md)."""
    spec = world.field
    parts: list[tuple[str, Grid64]] = [
        ("base field", el.base_field(spec, params)),
        (
            "opponent regions",
            el.personal_regions(
                spec,
                _opponents(world),
                params.defend_opponent_height,
                params.defend_opponent_radius_m,
            ),
        ),
        (
            "home regions",
            el.personal_regions(
                spec,
                _other_home(world, focal),
                -params.defend_home_height,
                params.defend_home_radius_m,
            ),
        ),
        (
            "distance from robot",
            el.distance_from(spec, (focal.x_m, focal.y_m), -params.defend_dish_slope_per_m),
        ),
    ]
    return _add_up(FieldKind.DEFEND_GOTO, parts, "max")


def _other_home(world: WorldState, focal: HomeRobot) -> list[Point]:
    return [(r.x_m, r.y_m) for r in world.home if r.id != focal.id]


def _opponents(world: WorldState) -> list[Point]:
    return [(opp.x_m, opp.y_m) for opp in world.opponents]


def intercept_towards_home_goal(spec: FieldSpec, point: Point, params: Params) -> Point:
    """The defence coordinate: ``mark_distance_m`` from the marked point towards the home goal
    centre, never closer to the goal than the goal area."""
    goal_x_m, goal_y_m = spec.home_goal_m
    dx, dy = goal_x_m - point[0], goal_y_m - point[1]
    distance_m = math.sqrt(dx * dx + dy * dy)
    step_m = min(params.mark_distance_m, distance_m)
    if distance_m > 0:
        point = (point[0] + dx / distance_m * step_m, point[1] + dy / distance_m * step_m)
    return keep_out_of_goal_area(spec, point, params)


def keep_out_of_goal_area(spec: FieldSpec, point: Point, params: Params) -> Point:
    """Field robots never target the home goal area (the goalie's); move such a target to the
    area's front edge."""
    area_x_m = -spec.half_length_m + params.goal_area_depth_m
    if point[0] < area_x_m and abs(point[1]) < params.goal_area_half_width_m:
        return (area_x_m, point[1])
    return point

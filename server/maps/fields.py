"""The four working fields of MAPS (paper §3.5), each built in the order its Algorithm gives.

Each builder returns a ``WorkingField``: the total, the contribution of every element (so the
dashboard can draw any one of them and a test can assert on it) and the chosen cell. This is the
numpy reference; ``server.maps.fast`` computes the same totals and choices without the parts.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from functools import lru_cache

import numpy as np

from server.field import BoolGrid, FieldSpec, Grid64
from server.maps import elements as el
from server.maps.params import Params
from server.world import HomeRobot, Mode, WorldState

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


def _add_up(
    kind: FieldKind,
    parts: list[tuple[str, Grid64]],
    pick: str,
    free: BoolGrid | None = None,
) -> WorkingField:
    """The elements' sum and its chosen cell: the first lowest (``min``) or highest (``max``)
    cell in [iy, ix] order among the ``free`` cells (all cells when none is free)."""
    total = parts[0][1].copy()
    for _, part in parts[1:]:
        total = total + part
    chosen: tuple[int, int] | None = None
    if pick != "none":
        score = total if pick == "min" else -total
        if free is not None and free.any():
            score = np.where(free, score, np.inf)
        flat = int(np.argmin(score))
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
    value continuation from the ball; add the distance from the ball; select the lowest cell.

    High value continuation runs "from the object to the boundary" (§3.4) over the field so far
    (base and regions) and is split in two elements with their own weights: what the opponents'
    regions raise above the base's running maximum (the shadow: nothing on an open ray), and the
    base's own rise on the line back from the ball (behind the ball: nothing ahead of it). See
    docs/planner.md, "Where a kick goes"."""
    spec = world.field
    base = el.base_field(spec, params)
    opponents = [(opp.x_m, opp.y_m) for opp in world.opponents]
    regions = el.personal_regions(
        spec, opponents, params.kick_opponent_height, params.kick_opponent_radius_m
    )
    running = el.high_value_continuation(base + regions, spec, ball, 1.0)
    running_base = el.high_value_continuation(base, spec, ball, 1.0)
    parts: list[tuple[str, Grid64]] = [
        ("base field", base),
        ("opponent regions", regions),
        ("high value continuation", params.kick_continuation_gain * (running - running_base)),
        (
            "distance from ball",
            el.dish(spec, ball, params.kick_dish_per_m2, params.kick_dish_slope_per_m),
        ),
        (
            "behind the ball",
            params.kick_behind_gain * (running_base - base[spec.cell_of(*ball)]),
        ),
        ("kick back", el.kick_back(spec, ball, params.kick_back_height)),
        (
            "short kick",
            el.short_kick(spec, ball, params.kick_short_height, params.kick_short_radius_m),
        ),
    ]
    return _add_up(FieldKind.KICK_TO, parts, "min")


def attack_goto_field(
    world: WorldState,
    ball: Point,
    focal: HomeRobot,
    params: Params,
    placed: Mapping[int, Point] | None = None,
    kicker: int | None = None,
    taken: Sequence[Point] = (),
) -> WorkingField:
    """Algorithm 3: set base field; add each other robot's personal region; add the focal robot's
    field-position mask; apply clear path to the ball; add the distance from the focal robot;
    select the lowest cell.

    ``placed`` puts a home robot's region at the target it was handed this frame instead of
    where it stands; the ``kicker`` casts no shadow (it is the passer); the chosen cell's target
    keeps ``target_spacing_m`` from every point in ``taken`` (docs/planner.md)."""
    spec = world.field
    regions_at = _home_points(world, focal, placed or {}) + _opponents(world)
    occluders = _home_points(world, focal, {}, kicker) + _opponents(world)
    parts: list[tuple[str, Grid64]] = [
        ("base field", el.base_field(spec, params)),
        (
            "robot regions",
            el.personal_regions(
                spec, regions_at, params.attack_robot_height, params.attack_robot_radius_m
            ),
        ),
        ("position mask", el.position_mask(spec, focal.role, params)),
        (
            "clear path to ball",
            el.clear_path_to_ball(
                spec, ball, occluders, params.clear_path_height, params.clear_path_radius_m
            ),
        ),
        (
            "distance from robot",
            el.dish(spec, (focal.x_m, focal.y_m), params.attack_dish_per_m2),
        ),
    ]
    free = free_cells(spec, params, Mode.ATTACK, taken)
    return _add_up(FieldKind.ATTACK_GOTO, parts, "min", free)


def defend_goto_field(
    world: WorldState,
    focal: HomeRobot,
    params: Params,
    placed: Mapping[int, Point] | None = None,
    taken: Sequence[Point] = (),
) -> WorkingField:
    """Algorithm 4: set base field; add each opposition robot's personal region; add a large
    negative personal region for each other home robot; add the negative distance from the focal
    robot; select the highest cell (the intercept towards the home goal is taken after).

    The focal robot's own region is left out: with it, a robot marking an opponent would repel
    itself from its own mark and oscillate (docs/planner.md). ``placed`` and ``taken`` are as in
    attack: a robot already handed a target marks from there."""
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
                _home_points(world, focal, placed or {}),
                -params.defend_home_height,
                params.defend_home_radius_m,
            ),
        ),
        (
            "distance from robot",
            el.dish(spec, (focal.x_m, focal.y_m), -params.defend_dish_per_m2),
        ),
    ]
    free = free_cells(spec, params, Mode.DEFEND, taken)
    return _add_up(FieldKind.DEFEND_GOTO, parts, "max", free)


def _home_points(
    world: WorldState, focal: HomeRobot, placed: Mapping[int, Point], skip: int | None = None
) -> list[Point]:
    """Every other home robot's point, in world order: its handed-out target if it has one."""
    return [placed.get(r.id, (r.x_m, r.y_m)) for r in world.home if r.id not in (focal.id, skip)]


def _opponents(world: WorldState) -> list[Point]:
    return [(opp.x_m, opp.y_m) for opp in world.opponents]


def free_cells(
    spec: FieldSpec, params: Params, mode: Mode, taken: Sequence[Point]
) -> BoolGrid | None:
    """The cells whose target (after the mode's intercept or goal-area rule) is at least
    ``target_spacing_m`` from every taken point; None when nothing is taken."""
    if not taken:
        return None
    x_m, y_m = cell_targets(spec, params, mode)
    spacing2 = params.target_spacing_m * params.target_spacing_m
    free: BoolGrid = np.ones(spec.shape, dtype=np.bool_)
    for tx, ty in taken:
        dx = x_m - tx
        dy = y_m - ty
        free &= ~(dx * dx + dy * dy < spacing2)
    return free


@lru_cache(maxsize=16)
def cell_targets(spec: FieldSpec, params: Params, mode: Mode) -> tuple[Grid64, Grid64]:
    """Every cell's target, as ``intercept_towards_home_goal`` (defence) or
    ``keep_out_of_goal_area`` (attack) computes it for the cell's centre: the same float
    operations, over the grid."""
    x_m, y_m = spec.cell_centres()
    if mode is Mode.DEFEND:
        goal_x_m, goal_y_m = spec.home_goal_m
        dx, dy = goal_x_m - x_m, goal_y_m - y_m
        distance_m = np.sqrt(dx * dx + dy * dy)
        step_m = np.minimum(params.mark_distance_m, distance_m)
        safe_m = np.where(distance_m > 0, distance_m, 1.0)
        x_m = np.where(distance_m > 0, x_m + dx / safe_m * step_m, x_m)
        y_m = np.where(distance_m > 0, y_m + dy / safe_m * step_m, y_m)
    area_x_m = -spec.half_length_m + params.goal_area_depth_m
    inside = (x_m < area_x_m) & (np.abs(y_m) < params.goal_area_half_width_m)
    targets = (np.where(inside, area_x_m, x_m), y_m.copy())
    for grid in targets:
        grid.setflags(write=False)
    return targets


def cell_target(spec: FieldSpec, cell: tuple[int, int], params: Params, mode: Mode) -> Point:
    """The target of a chosen cell in this mode."""
    centre = spec.centre_of(*cell)
    if mode is Mode.DEFEND:
        return intercept_towards_home_goal(spec, centre, params)
    return keep_out_of_goal_area(spec, centre, params)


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

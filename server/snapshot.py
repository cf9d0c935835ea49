"""World snapshots and plans as JSON (DESIGN.md §3): parse strictly, format plainly.

Parsing is the boundary where a person's file meets the pure core, so every problem is reported
as one ``SnapshotError`` naming where it is (``home[1].role: unknown role 'striker'``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from server.errors import UserError
from server.field import FieldSpec
from server.maps.params import ParamError, Params
from server.textfile import parse_json, read_text_file, shown
from server.world import MAX_PER_SIDE, Ball, HomeRobot, Opponent, Plan, Role, WorldState

FIELD_KEYS = ("length_m", "width_m", "goal_width_m", "goal_depth_m", "nx", "ny")
BALL_MARGIN_M = 0.03
"""Tracking noise may put the ball a little beyond a wall; further out is an error."""


class SnapshotError(ValueError):
    """A world snapshot that cannot be used; the message names the offending part."""


def _number(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SnapshotError(f"{where}: expected a number, got {shown(value)}")
    if not math.isfinite(value):
        raise SnapshotError(f"{where}: expected a finite number, got {value}")
    return float(value)


def _object(value: object, where: str, allowed: tuple[str, ...]) -> Mapping[str, Any]:
    if not isinstance(value, dict):
        raise SnapshotError(f"{where}: expected an object, got {shown(value)}")
    unknown = sorted(set(value) - set(allowed))
    if unknown:
        allowed_keys = ", ".join(allowed)
        raise SnapshotError(f"{where}: unknown key {shown(unknown[0])} (allowed: {allowed_keys})")
    return value


def _required(obj: Mapping[str, Any], key: str, where: str) -> Any:
    if key not in obj:
        raise SnapshotError(f"{where}: missing '{key}'")
    return obj[key]


def load_initial(path: str | Path) -> WorldState:
    """The world a tracker starts from (``--initial FILE.json``): a snapshot with home robots
    (their ids and roles); UserError naming the file and the problem."""
    text = read_text_file(path, "initial")
    try:
        world, _ = parse_world(text)
    except SnapshotError as error:
        raise UserError(f"initial {path}: {error}") from None
    if not world.home:
        raise UserError(f"initial {path}: no home robots to track")
    return world


def parse_world(text: str) -> tuple[WorldState, Params]:
    """A world snapshot and its parameter overrides from JSON text."""
    try:
        data = parse_json(text, parse_constant=_reject_constant)
    except ValueError as error:  # malformed, or nested deeper than Python's recursion limit
        raise SnapshotError(str(error)) from None
    return world_from_dict(data)


def _reject_constant(name: str) -> float:
    raise SnapshotError(f"{name} is not a number a world may hold")


def world_from_dict(data: object) -> tuple[WorldState, Params]:
    top = _object(data, "world", ("field", "ball", "home", "opponents", "params", "t_ns"))
    field = _field(top.get("field", {}))
    ball = _ball(_required(top, "ball", "world"), field)
    home_list = _required(top, "home", "world")
    if not isinstance(home_list, list):
        raise SnapshotError(f"home: expected a list of robots, got {shown(home_list)}")
    opp_list = _required(top, "opponents", "world")
    if not isinstance(opp_list, list):
        raise SnapshotError(f"opponents: expected a list, got {shown(opp_list)}")
    # Checked before any item is: a radio frame carries at most 255 of each.
    for name, items in (("home", home_list), ("opponents", opp_list)):
        if len(items) > MAX_PER_SIDE:
            raise SnapshotError(
                f"{name}: {len(items)} entries; a world holds at most {MAX_PER_SIDE}"
            )
    home = tuple(_home_robot(item, f"home[{i}]", field) for i, item in enumerate(home_list))
    opponents = tuple(_opponent(item, f"opponents[{i}]", field) for i, item in enumerate(opp_list))
    params = _params(top.get("params", {}))
    t_ns = top.get("t_ns", 0)
    if isinstance(t_ns, bool) or not isinstance(t_ns, int) or t_ns < 0:
        raise SnapshotError(f"t_ns: expected a non-negative integer, got {shown(t_ns)}")
    try:
        world = WorldState(ball=ball, home=home, opponents=opponents, field=field, t_ns=t_ns)
    except ValueError as error:
        raise SnapshotError(f"home: {error}") from None
    return world, params


def _field(value: object) -> FieldSpec:
    obj = _object(value, "field", FIELD_KEYS)
    try:
        return FieldSpec(**obj)
    except (TypeError, ValueError) as error:
        raise SnapshotError(str(error)) from None


def _ball(value: object, field: FieldSpec) -> Ball | None:
    if value is None:
        return None
    obj = _object(value, "ball", ("x", "y", "vx", "vy"))
    x_m = _number(_required(obj, "x", "ball"), "ball.x")
    y_m = _number(_required(obj, "y", "ball"), "ball.y")
    vx = _number(obj.get("vx", 0.0), "ball.vx")
    vy = _number(obj.get("vy", 0.0), "ball.vy")
    if not (field.inside_walls(x_m, y_m, -BALL_MARGIN_M) or field.inside_goal(x_m, y_m)):
        raise SnapshotError(f"ball: ({x_m}, {y_m}) is outside the field and its goals")
    return Ball(x_m, y_m, vx, vy)


def _check_on_field(field: FieldSpec, x_m: float, y_m: float, where: str) -> None:
    if not field.inside_walls(x_m, y_m):
        raise SnapshotError(
            f"{where}: ({x_m}, {y_m}) is outside the field "
            f"(|x| <= {field.half_length_m}, |y| <= {field.half_width_m})"
        )


def _home_robot(value: object, where: str, field: FieldSpec) -> HomeRobot:
    obj = _object(value, where, ("id", "x", "y", "theta", "role", "vx", "vy"))
    robot_id = _required(obj, "id", where)
    if isinstance(robot_id, bool) or not isinstance(robot_id, int) or not 0 <= robot_id <= 255:
        raise SnapshotError(f"{where}.id: expected an integer in [0, 255], got {shown(robot_id)}")
    x_m = _number(_required(obj, "x", where), f"{where}.x")
    y_m = _number(_required(obj, "y", where), f"{where}.y")
    theta = _number(obj.get("theta", 0.0), f"{where}.theta")
    role_name = _required(obj, "role", where)
    try:
        role = Role(role_name)
    except ValueError:
        names = ", ".join(role.value for role in Role)
        raise SnapshotError(
            f"{where}.role: unknown role {shown(role_name)} (expected one of {names})"
        ) from None
    _check_on_field(field, x_m, y_m, where)
    vx = _number(obj.get("vx", 0.0), f"{where}.vx")
    vy = _number(obj.get("vy", 0.0), f"{where}.vy")
    return HomeRobot(robot_id, x_m, y_m, theta, role, vx, vy)


def _opponent(value: object, where: str, field: FieldSpec) -> Opponent:
    obj = _object(value, where, ("x", "y", "vx", "vy"))
    x_m = _number(_required(obj, "x", where), f"{where}.x")
    y_m = _number(_required(obj, "y", where), f"{where}.y")
    _check_on_field(field, x_m, y_m, where)
    vx = _number(obj.get("vx", 0.0), f"{where}.vx")
    vy = _number(obj.get("vy", 0.0), f"{where}.vy")
    return Opponent(x_m, y_m, vx, vy)


def _params(value: object) -> Params:
    if not isinstance(value, dict):
        raise SnapshotError(f"params: expected an object, got {shown(value)}")
    try:
        return Params().updated(value)
    except ParamError as error:
        raise SnapshotError(f"params.{error}") from None


def world_to_dict(world: WorldState) -> dict[str, Any]:
    """The snapshot form of a world (the inverse of ``world_from_dict``, without params)."""
    spec = world.field
    return {
        "field": {key: getattr(spec, key) for key in FIELD_KEYS},
        "ball": None if world.ball is None else {"x": world.ball.x_m, "y": world.ball.y_m},
        "home": [
            {"id": r.id, "x": r.x_m, "y": r.y_m, "theta": r.theta_rad, "role": r.role.value}
            for r in world.home
        ],
        "opponents": [{"x": o.x_m, "y": o.y_m} for o in world.opponents],
    }


def plan_to_dict(plan: Plan) -> dict[str, Any]:
    """The Plan object of DESIGN.md §3 (targets rounded to 0.1 mm)."""
    out: dict[str, Any] = {
        "mode": plan.mode.value,
        "kicker": plan.kicker,
        "robots": [
            {
                "id": robot.id,
                "role": robot.role.value,
                "command": robot.command.value,
                "target": {"x": round(robot.target_x_m, 4), "y": round(robot.target_y_m, 4)},
                "health": robot.health.value,
            }
            for robot in plan.robots
        ],
        "elapsed_us": round(plan.elapsed_us, 1),
    }
    if plan.notes:
        out["notes"] = list(plan.notes)
    return out

"""The match and the working fields as Foxglove's own message types (JSON encoding), so a
recording opens in Foxglove or Lichtblick with nothing installed: robots as cylinders with a
heading arrow, the ball as a sphere, each plan target as a small arrow tip, every working field
as a ``foxglove.Grid`` of float32 cells laid on the field (cell (0, 0) at the home corner)."""

from __future__ import annotations

import base64
import math
from typing import Any

import numpy as np
import numpy.typing as npt

from server.field import FieldSpec
from server.world import Plan, WorldState

FRAME_ID = "field"
FLOAT32 = 7
"""foxglove.NumericType FLOAT32."""
ROBOT_RADIUS_M = 0.075
ROBOT_HEIGHT_M = 0.12
BALL_DIAMETER_M = 0.0427
_HOME = {"r": 0.95, "g": 0.85, "b": 0.1, "a": 1.0}
_OPPONENT = {"r": 0.1, "g": 0.35, "b": 0.9, "a": 1.0}
_BALL = {"r": 1.0, "g": 0.47, "b": 0.0, "a": 1.0}
_TARGET = {"r": 1.0, "g": 1.0, "b": 1.0, "a": 0.8}
_IDENTITY = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}


def _time(t_ns: int) -> dict[str, int]:
    return {"sec": t_ns // 1_000_000_000, "nsec": t_ns % 1_000_000_000}


def _yaw(theta_rad: float) -> dict[str, float]:
    z, w = round(math.sin(theta_rad / 2), 4), round(math.cos(theta_rad / 2), 4)
    return {"x": 0.0, "y": 0.0, "z": z, "w": w}


def _pose(x_m: float, y_m: float, z_m: float, orientation: dict[str, float] = _IDENTITY) -> Any:
    # A tenth of a millimetre is far below what a viewer shows, and compresses to a third.
    position = {"x": round(x_m, 4), "y": round(y_m, 4), "z": round(z_m, 4)}
    return {"position": position, "orientation": orientation}


def _entity(t_ns: int, entity_id: str, **primitives: list[Any]) -> dict[str, Any]:
    return {
        "timestamp": _time(t_ns),
        "frame_id": FRAME_ID,
        "id": entity_id,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": False,
        "metadata": [],
        **primitives,
    }


def scene_update(t_ns: int, world: WorldState, plan: Plan | None) -> dict[str, Any]:
    """The robots, the opponents, the ball and the plan's targets as one foxglove.SceneUpdate."""
    size = {"x": 2 * ROBOT_RADIUS_M, "y": 2 * ROBOT_RADIUS_M, "z": ROBOT_HEIGHT_M}
    home = [
        {
            "pose": _pose(r.x_m, r.y_m, ROBOT_HEIGHT_M / 2, _yaw(r.theta_rad)),
            "size": size,
            "color": _HOME,
        }
        for r in world.home
    ]
    arrows = [
        {
            "pose": _pose(r.x_m, r.y_m, ROBOT_HEIGHT_M, _yaw(r.theta_rad)),
            "shaft_length": ROBOT_RADIUS_M,
            "shaft_diameter": 0.01,
            "head_length": 0.03,
            "head_diameter": 0.03,
            "color": _BALL,
        }
        for r in world.home
    ]
    opponents = [
        {"pose": _pose(o.x_m, o.y_m, ROBOT_HEIGHT_M / 2), "size": size, "color": _OPPONENT}
        for o in world.opponents
    ]
    entities = [
        _entity(t_ns, "home", cylinders=home, arrows=arrows),
        _entity(t_ns, "opponents", cylinders=opponents),
    ]
    ball = world.ball
    ball_size = {"x": BALL_DIAMETER_M, "y": BALL_DIAMETER_M, "z": BALL_DIAMETER_M}
    spheres = (
        []
        if ball is None
        else [
            {
                "pose": _pose(ball.x_m, ball.y_m, BALL_DIAMETER_M / 2),
                "size": ball_size,
                "color": _BALL,
            }
        ]
    )
    entities.append(_entity(t_ns, "ball", spheres=spheres))
    if plan is not None:
        target = {"x": 0.04, "y": 0.04, "z": 0.01}
        cubes = [
            {"pose": _pose(r.target_x_m, r.target_y_m, 0.005), "size": target, "color": _TARGET}
            for r in plan.robots
        ]
        entities.append(_entity(t_ns, "targets", cubes=cubes))
    return {"deletions": [], "entities": entities}


def grid(t_ns: int, spec: FieldSpec, values: npt.NDArray[np.floating[Any]]) -> dict[str, Any]:
    """One working field ([iy, ix], float32) as a foxglove.Grid over the field."""
    cells = np.ascontiguousarray(values, dtype="<f4")
    nx = cells.shape[1]
    return {
        "timestamp": _time(t_ns),
        "frame_id": FRAME_ID,
        "pose": _pose(-spec.half_length_m, -spec.half_width_m, 0.0),
        "column_count": nx,
        "cell_size": {"x": spec.cell_w_m, "y": spec.cell_h_m},
        "row_stride": nx * 4,
        "cell_stride": 4,
        "fields": [{"name": "value", "offset": 0, "type": FLOAT32}],
        "data": base64.b64encode(cells.tobytes()).decode(),
    }

"""League vision packets to values in metres: one camera's detections, and the field spec.

Detections stay in the league frame (metres, by colour) until the cameras are merged, because
which colour is home and which goal is ours is known only then (``view.LeagueView``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from server.field import FieldSpec
from server.league.proto.ssl_vision_detection_pb2 import SSL_DetectionFrame, SSL_DetectionRobot
from server.league.proto.ssl_vision_geometry_pb2 import SSL_GeometryData
from server.league.view import MM_PER_M

MAX_ROBOT_ID = 255
"""Our robot ids are one byte (radio frame v1); league ids are 0-15."""
LEAGUE_GRID_NX = 60
"""Planner cells along a league field; across it, as many as keep cells near square."""


@dataclass(frozen=True, slots=True)
class Seen:
    """One object in one camera frame, league frame, metres."""

    x_m: float
    y_m: float
    theta_rad: float = math.nan
    robot_id: int = -1
    confidence: float = 1.0
    u_px: float = math.nan
    v_px: float = math.nan


@dataclass(frozen=True, slots=True)
class CameraFrame:
    camera_id: int
    frame_number: int
    t_capture_ns: int
    """The sender's clock (unix time, ns) when the image was taken."""
    t_sent_ns: int
    balls: tuple[Seen, ...]
    yellow: tuple[Seen, ...]
    blue: tuple[Seen, ...]


def _robot(robot: SSL_DetectionRobot) -> Seen:
    return Seen(
        robot.x / MM_PER_M,
        robot.y / MM_PER_M,
        robot.orientation if robot.HasField("orientation") else math.nan,
        robot.robot_id if robot.HasField("robot_id") and robot.robot_id <= MAX_ROBOT_ID else -1,
        robot.confidence,
        robot.pixel_x,
        robot.pixel_y,
    )


def _finite(seen: Seen) -> bool:
    return math.isfinite(seen.x_m) and math.isfinite(seen.y_m) and math.isfinite(seen.confidence)


def camera_frame(frame: SSL_DetectionFrame) -> CameraFrame:
    """One camera's detections; objects at non-finite positions are left out."""
    balls = tuple(
        Seen(
            b.x / MM_PER_M, b.y / MM_PER_M, confidence=b.confidence, u_px=b.pixel_x, v_px=b.pixel_y
        )
        for b in frame.balls
    )
    return CameraFrame(
        frame.camera_id,
        frame.frame_number,
        _seconds_to_ns(frame.t_capture),
        _seconds_to_ns(frame.t_sent),
        tuple(s for s in balls if _finite(s)),
        tuple(s for s in map(_robot, frame.robots_yellow) if _finite(s)),
        tuple(s for s in map(_robot, frame.robots_blue) if _finite(s)),
    )


def _seconds_to_ns(t_s: float) -> int:
    return round(t_s * 1e9) if math.isfinite(t_s) else 0


def league_grid(length_m: float, width_m: float, nx: int = LEAGUE_GRID_NX) -> tuple[int, int]:
    """(nx, ny) for a field: ``nx`` along it, ny keeping the cells about square."""
    return nx, max(2, round(nx * width_m / length_m))


def field_spec(geometry: SSL_GeometryData, nx: int = LEAGUE_GRID_NX) -> FieldSpec:
    """The field of a geometry packet (ValueError naming a bad size)."""
    size = geometry.field
    length_m, width_m = size.field_length / MM_PER_M, size.field_width / MM_PER_M
    if not (length_m > 0 and width_m > 0):
        raise ValueError(f"geometry: field {size.field_length} x {size.field_width} mm")
    grid_nx, grid_ny = league_grid(length_m, width_m, nx)
    return FieldSpec(
        length_m,
        width_m,
        size.goal_width / MM_PER_M,
        size.goal_depth / MM_PER_M,
        nx=grid_nx,
        ny=grid_ny,
    )

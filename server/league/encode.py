"""Our world as league vision packets (``--ssl-out``, and SSL logs exported from recordings).

The packet is what a league camera would send: one detection frame (camera ``camera_id``,
source OTHER) with the ball and both teams in millimetres of the league frame, our robots under
our colour with their ids, and the times the world was captured and the packet sent (unix
seconds). Geometry goes in its own packet, as league vision sends it.
"""

from __future__ import annotations

import math

from server.field import FieldSpec
from server.league.proto.ssl_vision_wrapper_pb2 import SSL_SOURCE_OTHER, SSL_WrapperPacket
from server.league.view import MM_PER_M, LeagueView, TeamColour
from server.world import WorldState

OUT_CONFIDENCE = 1.0
"""A tracked object, not one blob: the console sends only what it is sure of."""


def detection_packet(
    world: WorldState,
    view: LeagueView,
    *,
    frame_number: int,
    t_capture_s: float,
    t_sent_s: float,
    camera_id: int = 0,
) -> bytes:
    packet = SSL_WrapperPacket()
    packet.source = SSL_SOURCE_OTHER
    d = packet.detection
    d.frame_number = frame_number & 0xFFFFFFFF
    d.t_capture, d.t_sent, d.camera_id = t_capture_s, t_sent_s, camera_id
    if world.ball is not None:
        ball = d.balls.add()
        ball.confidence = OUT_CONFIDENCE
        ball.x, ball.y = _mm(view, world.ball.x_m, world.ball.y_m)
        ball.pixel_x = ball.pixel_y = 0.0
    ours, theirs = (
        (d.robots_yellow, d.robots_blue)
        if view.colour is TeamColour.YELLOW
        else (d.robots_blue, d.robots_yellow)
    )
    for robot in world.home:
        r = ours.add()
        r.confidence, r.robot_id = OUT_CONFIDENCE, robot.id
        r.x, r.y = _mm(view, robot.x_m, robot.y_m)
        r.orientation = view.angle_to_league(robot.theta_rad)
        r.pixel_x = r.pixel_y = 0.0
    for opponent in world.opponents:
        r = theirs.add()
        r.confidence = OUT_CONFIDENCE
        r.x, r.y = _mm(view, opponent.x_m, opponent.y_m)
        r.pixel_x = r.pixel_y = 0.0
    return packet.SerializeToString()


def geometry_packet(field: FieldSpec) -> bytes:
    packet = SSL_WrapperPacket()
    packet.source = SSL_SOURCE_OTHER
    size = packet.geometry.field
    size.field_length = round(field.length_m * MM_PER_M)
    size.field_width = round(field.width_m * MM_PER_M)
    size.goal_width = round(field.goal_width_m * MM_PER_M)
    size.goal_depth = round(field.goal_depth_m * MM_PER_M)
    size.boundary_width = 0
    return packet.SerializeToString()


def _mm(view: LeagueView, x_m: float, y_m: float) -> tuple[float, float]:
    lx, ly = view.to_league(x_m, y_m)
    return (lx * MM_PER_M, ly * MM_PER_M) if math.isfinite(lx + ly) else (0.0, 0.0)

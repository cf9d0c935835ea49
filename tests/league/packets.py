"""A test-only encoder of league packets, straight from the message definitions (the generated
classes serialise), in league units: millimetres, the league frame, unix seconds. Independent of
the console's own encoder, so the decoder is checked against the definitions, not against
itself."""

from __future__ import annotations

from collections.abc import Sequence

from server.league.proto.ssl_gc_referee_message_pb2 import Referee
from server.league.proto.ssl_vision_wrapper_pb2 import SSL_WrapperPacket

# (robot_id, x_mm, y_mm, orientation_rad)
Robot = tuple[int, float, float, float]


def detection(
    *,
    camera: int = 0,
    frame: int = 1,
    t_capture: float = 1_700_000_000.0,
    balls: Sequence[tuple[float, float]] = (),
    yellow: Sequence[Robot] = (),
    blue: Sequence[Robot] = (),
    confidence: float = 0.9,
) -> bytes:
    packet = SSL_WrapperPacket()
    d = packet.detection
    d.frame_number, d.t_capture, d.t_sent, d.camera_id = frame, t_capture, t_capture + 0.002, camera
    for x, y in balls:
        b = d.balls.add()
        b.confidence, b.x, b.y, b.pixel_x, b.pixel_y = confidence, x, y, 100.0, 100.0
    for team, robots in ((d.robots_yellow, yellow), (d.robots_blue, blue)):
        for robot_id, x, y, theta in robots:
            r = team.add()
            r.confidence, r.robot_id, r.x, r.y, r.orientation = confidence, robot_id, x, y, theta
            r.pixel_x, r.pixel_y = 200.0, 200.0
    return packet.SerializeToString()


def geometry(
    length_mm: int = 12000,
    width_mm: int = 9000,
    goal_width_mm: int = 1800,
    goal_depth_mm: int = 180,
) -> bytes:
    packet = SSL_WrapperPacket()
    f = packet.geometry.field
    f.field_length, f.field_width, f.goal_width, f.goal_depth = (
        length_mm,
        width_mm,
        goal_width_mm,
        goal_depth_mm,
    )
    f.boundary_width = 300
    return packet.SerializeToString()


def referee(
    command: str = "NORMAL_START",
    *,
    stage: str = "NORMAL_FIRST_HALF",
    counter: int = 1,
    blue_on_positive: bool | None = None,
    yellow_goalie: int = 0,
    blue_goalie: int = 0,
    t_us: int = 1_700_000_000_000_000,
    next_command: str | None = None,
    events: Sequence[str] = (),
) -> bytes:
    msg = Referee()
    msg.packet_timestamp = t_us
    msg.stage = Referee.Stage.Value(stage)
    msg.command = Referee.Command.Value(command)
    msg.command_counter, msg.command_timestamp = counter, t_us
    for info, name, goalie in (
        (msg.yellow, "Yellow", yellow_goalie),
        (msg.blue, "Blue", blue_goalie),
    ):
        info.name, info.score, info.red_cards, info.yellow_cards = name, 0, 0, 0
        info.timeouts, info.timeout_time, info.goalkeeper = 4, 300_000_000, goalie
    if blue_on_positive is not None:
        msg.blue_team_on_positive_half = blue_on_positive
    if next_command is not None:
        msg.next_command = Referee.Command.Value(next_command)
    for kind in events:
        event = msg.game_events.add()
        event.type = event.Type.Value(kind)
    return msg.SerializeToString()

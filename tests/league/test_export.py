"""A recording's world exported as an SSL log reads back as the same robots, in league units."""

from __future__ import annotations

from pathlib import Path

import orjson
import pytest
from mcap.writer import Writer

from server.field import FieldSpec
from server.league.log import SslLog
from server.league.replay import LogReplay, export_recording
from server.league.view import TeamColour
from server.league.wire import parse_wrapper
from server.recording import records, topics
from server.world import Ball, HomeRobot, Opponent, Role, WorldState

START_MONO_NS = 5_000_000_000
START_UTC = "2026-12-15T10:00:00+00:00"
UNIX_START_NS = 1_797_328_800_000_000_000  # date -u -d 2026-12-15T10:00:00Z +%s


def _recording(path: Path, frames: int = 30) -> None:
    field = FieldSpec(9.0, 6.0, 1.0, 0.18, nx=45, ny=30)
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start()
        name, schema = topics.MAPS_SCHEMAS[topics.WORLD]
        schema_id = writer.register_schema(name, "jsonschema", orjson.dumps(schema))
        channel = writer.register_channel(topics.WORLD, "json", schema_id)
        writer.add_metadata(
            "match",
            {"started_utc": START_UTC, "started_monotonic_ns": str(START_MONO_NS)},
        )
        for i in range(frames):
            t_ns = START_MONO_NS + i * 16_666_667
            world = WorldState(
                Ball(0.5, -0.25),
                (
                    HomeRobot(0, -4.0, 0.0, 0.0, Role.GOALIE),
                    HomeRobot(3, -1.0 + i * 0.01, 1.0, 0.5, Role.CENTRE),
                ),
                (Opponent(2.0, -1.5),),
                field,
                t_ns,
            )
            data = orjson.dumps({"seq": i, "world": records.world_body(world)})
            writer.add_message(channel, log_time=t_ns, data=data, publish_time=t_ns)
        writer.finish()


def test_a_recording_exports_as_an_ssl_log(tmp_path: Path) -> None:
    recording, out = tmp_path / "match.mcap", tmp_path / "match.log.gz"
    _recording(recording)
    assert export_recording(recording, out, TeamColour.BLUE) == (30, 0)
    with SslLog(out) as log:
        assert len(log) == 31  # the geometry, then one frame per world
        assert log.start_ns == UNIX_START_NS
        first = parse_wrapper(log.record(1).payload)
        assert first.source == 1  # SSL_SOURCE_OTHER
        d = first.detection
        assert d.t_capture == pytest.approx(UNIX_START_NS / 1e9)
        assert [(r.robot_id, r.x, r.y) for r in d.robots_blue] == [
            (0, -4000.0, 0.0),
            (3, -1000.0, 1000.0),
        ]
        assert [(r.x, r.y) for r in d.robots_yellow] == [(2000.0, -1500.0)]
        assert [(b.x, b.y) for b in d.balls] == [(500.0, -250.0)]
        frame = LogReplay(log, TeamColour.BLUE).frame_at(log.end_ns or 0)
        assert frame.world.field.length_m == 9.0
        robot = frame.world.robot(3)
        assert robot is not None and robot.x_m == pytest.approx(-0.71, abs=0.01)

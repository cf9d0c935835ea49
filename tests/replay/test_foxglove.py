"""The recording as Foxglove and Lichtblick read it: the robots and ball as foxglove.SceneUpdate
at the positions vision saw, each working field as a foxglove.Grid whose float32 cells are the
planner's field exactly, on channels with the schema names Foxglove knows."""

from __future__ import annotations

import base64

import numpy as np
import orjson
from mcap.reader import make_reader

from server.maps.planner import inspect_fields
from server.recording import records
from tests.replay.conftest import Recorded


def test_scene_and_grids_carry_the_match_under_foxglove_s_schema_names(recorded: Recorded) -> None:
    with recorded.path.open("rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None
        names = {
            summary.channels[c].topic: summary.schemas[summary.channels[c].schema_id].name
            for c in summary.channels
        }
        assert names["/foxglove/scene"] == "foxglove.SceneUpdate"
        assert names["/fields/kick_to"] == "foxglove.Grid"
        assert all(summary.channels[c].message_encoding == "json" for c in summary.channels)
        worlds = {}
        scenes = {}
        grids = {}
        for _, channel, message in reader.iter_messages(
            topics=["/world", "/foxglove/scene", "/fields/kick_to"]
        ):
            body = orjson.loads(message.data)
            if channel.topic == "/world":
                worlds[message.log_time] = body
            elif channel.topic == "/foxglove/scene":
                scenes[message.log_time] = body
            else:
                grids[message.log_time] = body
    assert len(scenes) == len(worlds)
    t_ns = sorted(grids)[len(grids) // 2]
    world = records.world_from_body(worlds[t_ns]["world"])
    entities = {e["id"]: e for e in scenes[t_ns]["entities"]}
    home = entities["home"]["cylinders"]
    assert len(home) == len(world.home)
    for shape, robot in zip(home, world.home, strict=True):
        assert abs(shape["pose"]["position"]["x"] - robot.x_m) < 1e-4
        assert abs(shape["pose"]["position"]["y"] - robot.y_m) < 1e-4
    assert world.ball is not None
    ball = entities["ball"]["spheres"][0]["pose"]["position"]
    assert abs(ball["x"] - world.ball.x_m) < 1e-4
    grid = grids[t_ns]
    nx, ny = grid["column_count"], world.field.ny
    assert grid["row_stride"] == nx * 4
    assert grid["fields"] == [{"name": "value", "offset": 0, "type": 7}]
    cells = np.frombuffer(base64.b64decode(grid["data"]), dtype="<f4").reshape(ny, nx)
    params = next(t.params for t in recorded.published if t.t_ns == t_ns)
    expected = inspect_fields(world, params).kick_to
    assert expected is not None
    assert np.array_equal(cells, expected.total.astype(np.float32))
    assert grid["pose"]["position"]["x"] == -world.field.length_m / 2

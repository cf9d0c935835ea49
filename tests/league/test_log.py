"""SSL logs: written and read back by their index, gzipped or not, and a cut log plays up to its
cut."""

from __future__ import annotations

import gzip
import struct
from pathlib import Path

import pytest

from server.league.log import LogError, MessageType, SslLog, SslLogWriter
from server.league.replay import LogReplay
from server.league.view import TeamColour
from tests.league import packets

T0_NS = 1_700_000_000_000_000_000
FRAME_NS = 16_666_667


def _game(path: Path, frames: int = 120) -> list[bytes]:
    """Two seconds of a game: geometry, a referee message every 10 frames, robot 2 walking
    along +x at 1 m/s (league frame, yellow), two cameras."""
    payloads = []
    with SslLogWriter(path) as writer:
        writer.write(T0_NS, MessageType.SSL_VISION_2014, packets.geometry())
        for i in range(frames):
            t_ns = T0_NS + i * FRAME_NS
            if i % 10 == 0:
                command, counter = ("STOP", 1) if i < 60 else ("FORCE_START", 2)
                referee = packets.referee(command, counter=counter)
                writer.write(t_ns, MessageType.SSL_REFBOX_2013, referee)
            x_mm = -1000.0 + i * FRAME_NS / 1e6
            for camera in (0, 1):
                data = packets.detection(
                    camera=camera,
                    frame=i,
                    t_capture=t_ns / 1e9,
                    yellow=[(2, x_mm, 500.0, 0.0)],
                    balls=[(0.0, 0.0)],
                )
                writer.write(t_ns + camera * 1000, MessageType.SSL_VISION_2014, data)
                payloads.append(data)
    return payloads


@pytest.mark.parametrize("name", ["game.log", "game.log.gz"])
def test_a_log_written_reads_back_record_for_record(tmp_path: Path, name: str) -> None:
    path = tmp_path / name
    payloads = _game(path)
    if name.endswith(".gz"):
        with gzip.open(path, "rb") as packed:
            assert packed.read(12) == b"SSL_LOG_FILE"
    with SslLog(path) as log:
        assert not log.truncated
        assert len(log) == 1 + 12 + len(payloads)
        vision = [log.record(i) for i in range(len(log)) if log.types[i] == 4]
        assert [r.payload for r in vision[1:]] == payloads  # the first is the geometry
        assert log.start_ns == T0_NS
        t_ns = T0_NS + 30 * FRAME_NS
        at, after = log.index_at(t_ns), log.index_after(t_ns)
        assert log.record(at).t_ns == t_ns < log.record(at + 1).t_ns
        assert log.record(after).t_ns == t_ns > log.record(after - 1).t_ns
        assert log.index_at(T0_NS - 1) == -1


def test_the_header_is_the_documented_one(tmp_path: Path) -> None:
    path = tmp_path / "one.log"
    with SslLogWriter(path) as writer:
        writer.write(5, MessageType.SSL_REFBOX_2013, b"abc")
    assert (
        path.read_bytes()
        == b"SSL_LOG_FILE" + struct.pack(">i", 1) + struct.pack(">qii", 5, 3, 3) + b"abc"
    )


def test_replay_gives_the_world_at_a_time(tmp_path: Path) -> None:
    path = tmp_path / "game.log"
    _game(path)
    with SslLog(path) as log:
        replay = LogReplay(log, TeamColour.YELLOW)
        frame = replay.frame_at(T0_NS + 90 * FRAME_NS)
        robot = frame.world.robot(2)
        assert robot is not None
        assert robot.x_m == pytest.approx(-1.0 + 90 * FRAME_NS / 1e9, abs=0.01)
        assert robot.vx_mps == pytest.approx(1.0, abs=0.2)
        assert frame.world.field.length_m == 12.0
        assert frame.referee is not None and frame.referee.command == "FORCE_START"
        early = replay.frame_at(T0_NS + 20 * FRAME_NS)
        assert early.referee is not None and early.referee.command == "STOP"
        events = list(replay.referee_events())
        assert [d for _, _, d in events if "START" in d or "STOP" in d] == [
            "STOP: stop (NORMAL_FIRST_HALF)",
            "FORCE_START: play (NORMAL_FIRST_HALF)",
        ]
        assert events[1][0] == T0_NS + 60 * FRAME_NS
        assert [e.t_ns for e in replay.events()] == [t for t, _, _ in events]
        after = replay.frame_after(T0_NS + 90 * FRAME_NS)
        before = replay.frame_before(T0_NS + 90 * FRAME_NS)
        assert after is not None and after.t_ns == T0_NS + 90 * FRAME_NS + 1000  # camera 1
        assert before is not None and before.t_ns == T0_NS + 89 * FRAME_NS + 1000
        assert replay.frame_before(T0_NS) is None


def test_a_truncated_log_plays_up_to_its_cut(tmp_path: Path) -> None:
    whole = tmp_path / "whole.log"
    _game(whole)
    data = whole.read_bytes()
    cut = tmp_path / "cut.log"
    cut.write_bytes(data[: len(data) * 2 // 3 + 7])  # through the middle of a record
    with SslLog(whole) as full, SslLog(cut) as log:
        assert log.truncated and "cut short" in (log.problem or "")
        assert 0 < len(log) < len(full)
        last = log.record(len(log) - 1)
        assert last == full.record(len(log) - 1)
        replay = LogReplay(log)
        frame = replay.frame_at(log.end_ns or 0)
        robot = frame.world.robot(2)
        assert robot is not None  # the last whole frames still play
        assert frame.world.t_ns > 0
        whole_records = len(full)
    packed = tmp_path / "cut.log.gz"
    compressed = gzip.compress(data)
    packed.write_bytes(compressed[: len(compressed) // 2])
    with SslLog(packed) as log:
        assert log.truncated and 0 < len(log) < whole_records


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "empty"),
        (b"NOT_A_LOG_AT_ALL", "no SSL_LOG_FILE header"),
        (b"SSL_LOG_FILE" + struct.pack(">i", 2), "version 2"),
    ],
)
def test_not_a_log_is_one_clear_error(tmp_path: Path, content: bytes, message: str) -> None:
    path = tmp_path / "bad.log"
    path.write_bytes(content)
    with pytest.raises(LogError, match=message):
        SslLog(path)

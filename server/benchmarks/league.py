"""``maps-console bench league``: league interop on a division A field.

- packet in to plan out: one camera's SSL_WrapperPacket (11 v 11 and the ball) decoded, merged
  with the other three cameras, tracked, planned by MAPS over a 60x45 grid and turned into the
  simulator's robot commands; p99 and p50 of single iterations (wall time, and the thread's CPU
  time, which a busy neighbour on a shared machine does not inflate), beside the planner alone
  on the same worlds (the ratio is what the league layer adds).
- SSL log: a 10-minute game (4 cameras at 75 Hz and the referee at 10 Hz) opened by its index,
  beside reading the whole file into memory (the naive way), plain and gzipped; a seek (the
  world at a random time) beside decoding one packet.
"""

from __future__ import annotations

import gzip
import math
import random
import statistics
import tempfile
import time
from pathlib import Path

from server.benchmarks.harness import Case, median_us
from server.league.log import MessageType, SslLog, SslLogWriter
from server.league.proto.ssl_gc_referee_message_pb2 import Referee
from server.league.proto.ssl_vision_wrapper_pb2 import SSL_WrapperPacket
from server.league.replay import LogReplay
from server.league.simcmd import robot_control
from server.league.view import TeamColour
from server.league.vision import LeagueVision
from server.league.wire import parse_wrapper
from server.maps.planner import Planner, plan_step, warm_up
from server.world import WorldState

CAMERAS = 4
CAMERA_HZ = 75.0
LENGTH_MM, WIDTH_MM = 12000, 9000
PACKET_TO_PLAN_P99_US = 2000.0
LOG_OPEN_US = 2_000_000.0
LOG_SEEK_US = 50_000.0


def _geometry() -> bytes:
    packet = SSL_WrapperPacket()
    f = packet.geometry.field
    f.field_length, f.field_width, f.goal_width, f.goal_depth, f.boundary_width = (
        LENGTH_MM,
        WIDTH_MM,
        1800,
        180,
        300,
    )
    return packet.SerializeToString()


def _camera_packet(camera: int, frame: int, t_s: float) -> bytes:
    """Camera ``camera`` (a quarter of the field, with overlaps) at time ``t_s``: 11 robots a
    side circling slowly and a ball rolling."""
    packet = SSL_WrapperPacket()
    d = packet.detection
    d.frame_number, d.t_capture, d.t_sent, d.camera_id = frame, t_s, t_s + 0.003, camera
    qx, qy = (-1 if camera % 2 == 0 else 1), (-1 if camera < 2 else 1)

    def visible(x: float, y: float) -> bool:
        return x * qx > -600 and y * qy > -600  # each camera sees 0.6 m past the centre lines

    bx, by = 3000.0 * math.sin(0.2 * t_s), 2000.0 * math.cos(0.3 * t_s)
    if visible(bx, by):
        b = d.balls.add()
        b.confidence, b.x, b.y, b.pixel_x, b.pixel_y = 0.95, bx, by, 10.0, 10.0
    for team, sign in ((d.robots_yellow, -1.0), (d.robots_blue, 1.0)):
        for i in range(11):
            phase = 0.1 * t_s + i * 0.57
            x = sign * (500.0 + 420.0 * i) + 200.0 * math.cos(phase)
            y = -4000.0 + 760.0 * i + 200.0 * math.sin(phase)
            if visible(x, y):
                r = team.add()
                r.confidence, r.robot_id, r.x, r.y, r.orientation = 0.9, i, x, y, phase
                r.pixel_x, r.pixel_y = 20.0, 20.0
    return packet.SerializeToString()


def _referee(t_s: float, counter: int) -> bytes:
    msg = Referee()
    msg.packet_timestamp = msg.command_timestamp = int(t_s * 1e6)
    msg.stage, msg.command, msg.command_counter = (
        Referee.NORMAL_FIRST_HALF,
        Referee.FORCE_START,
        counter,
    )
    for info in (msg.yellow, msg.blue):
        info.name, info.score, info.red_cards, info.yellow_cards = "team", 0, 0, 0
        info.timeouts, info.timeout_time, info.goalkeeper = 4, 300_000_000, 0
    msg.blue_team_on_positive_half = True
    return msg.SerializeToString()


def _stream(seconds: float) -> list[tuple[int, bytes]]:
    """(receive time ns, datagram) of every camera, interleaved as they would arrive."""
    out = []
    frames = int(seconds * CAMERA_HZ)
    t0_s = 1_700_000_000.0
    for frame in range(frames):
        for camera in range(CAMERAS):
            t_s = t0_s + frame / CAMERA_HZ + camera * 0.002
            out.append((round(t_s * 1e9), _camera_packet(camera, frame, t_s)))
    return out


def _packet_to_plan(quick: bool) -> list[Case]:
    warm_up()
    stream = _stream(2.0 if quick else 8.0)
    vision = LeagueVision(TeamColour.YELLOW)
    vision.feed(_geometry(), stream[0][0])
    vision.set_side(False)
    planner = Planner()
    for t_ns, data in stream[: CAMERAS * 30]:  # the tracks settle; the planner compiles
        vision.feed(data, t_ns)
        vision.step()
        planner.step(vision.world())
    assert vision.field.shape == (45, 60), vision.field.shape
    samples: list[float] = []
    cpu: list[float] = []
    plan_only: list[float] = []
    worlds: list[WorldState] = []
    for t_ns, data in stream[CAMERAS * 30 :]:
        start, start_cpu = time.perf_counter_ns(), time.thread_time_ns()
        vision.feed(data, t_ns)
        vision.step()
        world = vision.world()
        plan = planner.step(world)
        robot_control(plan, world, vision.view)
        cpu.append((time.thread_time_ns() - start_cpu) / 1e3)
        samples.append((time.perf_counter_ns() - start) / 1e3)
        worlds.append(world)
    assert len(worlds[-1].home) == 11, worlds[-1].home
    assert len(worlds[-1].opponents) == 11, worlds[-1].opponents
    for world in worlds:
        start = time.perf_counter_ns()
        plan_step(world)
        plan_only.append((time.perf_counter_ns() - start) / 1e3)
    p99 = statistics.quantiles(samples, n=100)[98]
    base_p99 = statistics.quantiles(plan_only, n=100)[98]
    extra = {
        "statistic": "p99 of single iterations",
        "p50_us": round(statistics.median(samples), 1),
        "cpu_p99_us": round(statistics.quantiles(cpu, n=100)[98], 1),
        "cpu_p50_us": round(statistics.median(cpu), 1),
        "baseline_p50_us": round(statistics.median(plan_only), 1),
        "iterations": len(samples),
        "grid": "60x45",
        "field_m": [LENGTH_MM / 1000, WIDTH_MM / 1000],
        "packets_dropped": vision.counts.dropped_total,
    }
    name = "league packet-to-plan 11v11 divA 60x45 p99"
    return [Case(name, p99, "plan alone, same worlds, p99", base_p99, PACKET_TO_PLAN_P99_US, extra)]


def write_game(path: Path, seconds: float) -> int:
    """A game of ``seconds``: geometry once a second, the referee at 10 Hz, four cameras."""
    payloads = [_camera_packet(c, f, f / CAMERA_HZ) for f in range(150) for c in range(CAMERAS)]
    geometry = _geometry()
    t0_ns = 1_700_000_000_000_000_000
    frame_ns = round(1e9 / CAMERA_HZ)
    records = 0
    with SslLogWriter(path) as writer:
        for frame in range(int(seconds * CAMERA_HZ)):
            t_ns = t0_ns + frame * frame_ns
            if frame % int(CAMERA_HZ) == 0:
                writer.write(t_ns, MessageType.SSL_VISION_2014, geometry)
            if frame % int(CAMERA_HZ / 10) == 0:
                writer.write(t_ns, MessageType.SSL_REFBOX_2013, _referee(t_ns / 1e9, 1))
            for camera in range(CAMERAS):
                payload = payloads[(frame % 150) * CAMERAS + camera]
                writer.write(t_ns + camera * 2_000_000, MessageType.SSL_VISION_2014, payload)
            records += CAMERAS + 2
    return records


def _log_cases(quick: bool) -> list[Case]:
    seconds = 60.0 if quick else 600.0
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "game.log"
        write_game(path, seconds)
        size = path.stat().st_size
        opens = []
        for _ in range(3):
            start = time.perf_counter()
            log = SslLog(path)
            opens.append((time.perf_counter() - start) * 1e6)
            log.close()
        read_whole = median_us(path.read_bytes, min_time_s=0.5, repeat=3)
        packed = path.with_suffix(".log.gz")
        packed.write_bytes(gzip.compress(path.read_bytes(), compresslevel=6))
        start = time.perf_counter()
        SslLog(packed).close()
        open_gz_us = (time.perf_counter() - start) * 1e6
        gunzip_us = median_us(
            lambda: gzip.decompress(packed.read_bytes()), min_time_s=0.5, repeat=3
        )
        packed_mb = round(packed.stat().st_size / 1e6, 1)
        log = SslLog(path)
        try:
            replay = LogReplay(log)
            rng = random.Random(7)
            start_ns, end_ns = log.start_ns or 0, log.end_ns or 0
            seeks = []
            for _ in range(20 if quick else 60):
                t_ns = rng.randrange(start_ns, end_ns)
                start = time.perf_counter()
                frame = replay.frame_at(t_ns)
                seeks.append((time.perf_counter() - start) * 1e6)
            assert len(frame.world.home) > 0
            one = log.record(log.index_at(start_ns + 10**9)).payload
            parse_us = median_us(lambda: parse_wrapper(one), min_time_s=0.1)
            records = len(log)
        finally:
            log.close()
    minutes = f"{seconds / 60:g}-minute"
    extra = {"records": records, "size_mb": round(size / 1e6, 1)}
    return [
        Case(
            f"ssl-log open {minutes} game (index)",
            statistics.median(opens),
            "read the whole file into memory",
            read_whole,
            LOG_OPEN_US,
            extra,
        ),
        Case(
            f"ssl-log open {minutes} game, gzipped (unpack once, index)",
            open_gz_us,
            "gunzip the whole file into memory",
            gunzip_us,
            LOG_OPEN_US,
            {"size_mb": packed_mb},
        ),
        Case(
            f"ssl-log seek {minutes} game (world at a random time)",
            statistics.median(seeks),
            "parse one vision packet",
            parse_us,
            LOG_SEEK_US,
            {"max_us": round(max(seeks), 1), "seeks": len(seeks)},
        ),
    ]


def cases(quick: bool) -> list[Case]:
    return [*_packet_to_plan(quick), *_log_cases(quick)]

"""Hostile files given to the commands as a user would: deep JSON, huge worlds, a huge field, huge
strings, FIFOs, images whose header claims billions of pixels. Each is one line and exit 2."""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import cv2
import numpy as np
import pytest

from server.console.sources import open_source, parse_source
from server.sim.camera import SimCamera
from server.vision.calibration import save_calibration
from tests.faults.battery import FaultRecorder
from tests.maps.test_plan_cli import WORLD

pytestmark = pytest.mark.faults
CAMERA = SimCamera()
DEEP = "[" * 10_000 + "]" * 10_000


def _run(*args: str, timeout_s: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "server", *args],
        capture_output=True,
        text=True,
        timeout=timeout_s,
        check=False,
    )


def _one_clear_line(result: subprocess.CompletedProcess[str], *words: str) -> str:
    assert result.returncode == 2, result.stderr[-3000:]
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr[-3000:]
    assert len(lines[0]) < 600
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("files")
    save_calibration(CAMERA.calibration(), root / "camera.json")
    (root / "deep.json").write_text(DEEP)
    frames = root / "frames"
    frames.mkdir()
    cv2.imwrite(str(frames / "a.png"), np.zeros((580, 780, 3), np.uint8))
    return root


@pytest.mark.slow
def test_json_nested_10000_deep_is_one_line_in_plan_vision_and_serve(
    files: Path, faults: FaultRecorder
) -> None:
    """10,000-deep JSON as a world, a calibration and a start world: exit 2, one line."""
    deep = str(files / "deep.json")
    runs = {
        "plan --world": _run("plan", "--world", deep),
        "vision --calibration": _run(
            "vision", "--frames", str(files / "frames"), "--calibration", deep
        ),
        "serve --initial": _run(
            "serve", "--initial", deep, "--no-record", "--port", "0", "--viser-port", "-1"
        ),
    }
    for run in runs.values():
        _one_clear_line(run, "nested too deeply")
    faults.row("10,000-deep JSON (plan, vision --calibration, serve --initial)", len(runs))


def _world_file(tmp_path: Path, **changes: object) -> str:
    path = tmp_path / "world.json"
    path.write_text(json.dumps({**WORLD, **changes}))
    return str(path)


def test_a_world_with_more_than_255_opponents_is_refused(tmp_path: Path) -> None:
    """A world of 300 opponents (a radio frame carries at most 255): refused before planning."""
    opponents = [{"x": 0.5, "y": 0.3}] * 300
    result = _run("plan", "--world", _world_file(tmp_path, opponents=opponents))
    _one_clear_line(result, "opponents: 300 entries", "at most 255")


def test_a_field_of_1e300_metres_is_refused(tmp_path: Path) -> None:
    field = {"length_m": 1e300, "width_m": 1.525, "goal_width_m": 0.5}
    result = _run("plan", "--world", _world_file(tmp_path, field=field))
    _one_clear_line(result, "field.length_m must be at most 20 m")


def test_an_error_naming_a_huge_string_stays_short(tmp_path: Path) -> None:
    """A role of three million characters: the error quotes 60 of them."""
    home = [dict(WORLD["home"][0], role="x" * 3_000_000)]  # type: ignore[index]
    result = _run("plan", "--world", _world_file(tmp_path, home=home))
    line = _one_clear_line(result, "home[0].role: unknown role", "3000000 characters")
    assert len(line) < 400


def test_a_100_mb_world_is_refused_unread(tmp_path: Path) -> None:
    path = tmp_path / "huge.json"
    with path.open("wb") as stream:
        stream.truncate(100 * 1024 * 1024)  # sparse: no disk used
    _one_clear_line(_run("plan", "--world", str(path)), "104857600 bytes", "at most")


def test_a_fifo_given_as_a_world_a_calibration_or_a_frame_is_refused_without_hanging(
    files: Path, tmp_path: Path, faults: FaultRecorder
) -> None:
    """A FIFO nobody writes, as a world, a start world, a calibration and a frame."""
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    frames = tmp_path / "frames"
    frames.mkdir()
    os.mkfifo(frames / "frame.png")
    calibration = str(files / "camera.json")
    runs = [
        _run("plan", "--world", str(fifo), timeout_s=60),
        _run("vision", "--frames", str(files / "frames"), "--calibration", str(fifo)),
        _run(
            "vision",
            "--frames",
            str(files / "frames"),
            "--calibration",
            calibration,
            "--initial",
            str(fifo),
        ),
    ]
    for run in runs:
        _one_clear_line(run, "not a regular file")
    frame = _run("vision", "--frames", str(frames), "--calibration", calibration, timeout_s=60)
    assert frame.returncode == 2
    assert "frame.png: not a regular file" in frame.stderr
    faults.row("a FIFO as world, start world, calibration, frame", len(runs) + 1)


def _png_claiming(width: int, height: int) -> bytes:
    """A PNG whose header claims width x height RGB pixels, with one row of data."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
        )

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    row = zlib.compress(b"\x00" * (1 + 3 * width))
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", row) + chunk(b"IEND", b"")


def _jpeg_claiming(width: int, height: int) -> bytes:
    """A real 16x16 JPEG with its frame header (SOF0) rewritten to claim width x height."""
    ok, encoded = cv2.imencode(".jpg", np.full((16, 16, 3), 128, np.uint8))
    assert ok
    data = bytearray(encoded.tobytes())
    sof = data.index(b"\xff\xc0")
    data[sof + 5 : sof + 9] = struct.pack(">HH", height, width)
    return bytes(data)


def test_an_image_claiming_30000x30000_pixels_is_refused_from_its_header(
    files: Path, tmp_path: Path, faults: FaultRecorder
) -> None:
    """A 30000x30000 PNG header (and a 9000x9000 JPEG) in vision and serve --source frames."""
    frames = tmp_path / "frames"
    frames.mkdir()
    (frames / "big.png").write_bytes(_png_claiming(30_000, 30_000))
    (frames / "big.jpg").write_bytes(_jpeg_claiming(9000, 9000))
    calibration = str(files / "camera.json")
    result = _run("vision", "--frames", str(frames), "--calibration", calibration)
    assert result.returncode == 2
    # Pillow refuses to open more than 179 million pixels: the header is as far as it goes.
    assert "big.png is over 178956970 pixels; vision reads at most" in result.stderr
    assert "big.jpg is 9000x9000 pixels" in result.stderr
    source, _ = open_source(parse_source(f"frames:{frames}"), calibration=Path(calibration))
    try:
        errors = [frame.error for frame in iter(source.read, None) if frame.image is None]
    finally:
        source.close()
    assert any("big.png is over 178956970 pixels" in str(e) for e in errors), errors
    assert any("big.jpg is 9000x9000 pixels" in str(e) for e in errors), errors
    faults.row("images whose header claims 30000x30000 / 9000x9000 (vision, serve)", 4)

"""``maps-console vision`` on real files: JSON lines per DESIGN.md §3, ids from --initial,
bad frames skipped with a message, bad inputs as one clear line and a non-zero exit."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from server.cli import main
from server.sim.camera import SimCamera
from server.snapshot import world_to_dict
from server.vision.calibration import save_calibration
from tests.vision.scenes import truth

CAMERA = SimCamera()


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("recording")
    frames = root / "frames"
    frames.mkdir()
    rng = np.random.default_rng(4)
    for i in range(6):
        cv2.imwrite(str(frames / f"frame{i:03d}.png"), CAMERA.render(truth(i / 30), rng))
    (frames / "frame003x.png").write_bytes(b"truncated")  # sorts between 3 and 4
    cv2.imwrite(str(frames / "frame005x.png"), np.zeros((480, 640, 3), np.uint8))
    save_calibration(CAMERA.calibration(), root / "camera.json")
    (root / "initial.json").write_text(json.dumps(world_to_dict(truth(0.0))))
    return root


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["vision", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_json_lines_carry_tracked_ids_and_skip_bad_frames(
    recording: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, err = _run(
        capsys,
        "--frames", str(recording / "frames"),
        "--calibration", str(recording / "camera.json"),
        "--initial", str(recording / "initial.json"),
        "--json", "--fps", "30",
    )  # fmt: skip
    assert code == 0
    lines = [json.loads(line) for line in out.splitlines()]
    assert [line["frame"] for line in lines] == [0, 1, 2, 3, 5, 6]  # file order; 4 and 7 bad
    assert "frame 4 (frame003x.png): cannot decode" in err
    assert "frame 7 (frame005x.png): frame is 640x480 but the calibration is for 780x580" in err
    assert "2 of 8 frames skipped" in err
    last = lines[-1]
    assert last["t_ns"] == round(6 * 1e9 / 30)
    assert {"field", "ball", "home", "opponents"} <= set(last)
    real = truth(5 / 30)  # frame005.png is the file at index 6
    for robot in last["home"]:
        twin = real.robot(robot["id"])
        assert twin is not None and robot["role"] == twin.role.value
        assert math.hypot(robot["x"] - twin.x_m, robot["y"] - twin.y_m) < 0.01
        assert robot["age_ns"] == 0
    assert len(last["home"]) == 5 and len(last["opponents"]) == 5
    assert math.hypot(last["ball"]["x"] - real.ball.x_m, last["ball"]["y"] - real.ball.y_m) < 0.01  # type: ignore[union-attr]


def test_text_output_without_json(recording: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(
        capsys,
        "--frames",
        str(recording / "frames"),
        "--calibration",
        str(recording / "camera.json"),
    )
    assert code == 0
    assert out.splitlines()[0].startswith("frame 0 t=0.0ms ball (")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--frames", "{root}/nowhere", "--calibration", "{root}/camera.json"], "no such folder"),
        (
            ["--frames", "{root}/frames", "--calibration", "{root}/initial.json"],
            "missing 'image_size'",
        ),
        (
            [
                "--frames",
                "{root}/frames",
                "--calibration",
                "{root}/camera.json",
                "--initial",
                "{root}/camera.json",
            ],
            "initial",
        ),
        (
            ["--frames", "{root}/frames", "--calibration", "{root}/camera.json", "--fps", "-3"],
            "--fps",
        ),
        (["--video", "{root}/none.avi", "--calibration", "{root}/camera.json"], "no such file"),
        (
            ["--calibration", "{root}/camera.json"],
            "one of the arguments --frames --video is required",
        ),
    ],
)
def test_bad_input_is_one_clear_line(
    recording: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    code, out, err = _run(capsys, *(a.format(root=recording) for a in args))
    assert code != 0 and out == ""
    assert err.count("\n") == 1 and message in err and "Traceback" not in err


def test_the_installed_command_runs(recording: Path) -> None:
    done = subprocess.run(
        [
            sys.executable, "-m", "server", "vision",
            "--frames", str(recording / "frames"),
            "--calibration", str(recording / "camera.json"),
            "--json",
        ],
        capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert len(done.stdout.splitlines()) == 6

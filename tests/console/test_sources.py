"""Source selection for ``serve --source`` on real files, a stalled camera, and bad input."""

from __future__ import annotations

import json
import threading
from pathlib import Path

import cv2
import numpy as np
import pytest

from server.cli import main
from server.console.clock import ManualClock
from server.console.loop import MatchLoop
from server.console.settings import ConsoleSettings
from server.console.sim_source import SimSource
from server.console.sources import CameraSource, open_source, parse_source
from server.errors import UserError
from server.radio.pipe import PipeLink
from server.snapshot import world_to_dict
from server.vision.calibration import save_calibration
from server.vision.sources import CapturedFrame


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, Path]:
    """A folder of 30 frames of a simulated match, its calibration and its start world."""
    folder = tmp_path_factory.mktemp("frames")
    sim = SimSource()
    initial = folder.parent / "initial.json"
    initial.write_text(json.dumps(world_to_dict(sim.truth())))
    for i in range(30):
        frame = sim.read()
        assert frame.image is not None
        cv2.imwrite(str(folder / f"{i:04d}.png"), frame.image)
    calibration = folder.parent / "calibration.json"
    save_calibration(sim.calibration(), calibration)
    return folder, calibration, initial


def test_a_frame_folder_plays_through_the_loop_then_holds_the_robots(
    recorded: tuple[Path, Path, Path],
) -> None:
    folder, calibration, _ = recorded
    source, calib = open_source(parse_source(f"frames:{folder}"), calibration=calibration)
    clock = ManualClock()
    radio = PipeLink()
    loop = MatchLoop(source, calib, radio, clock=clock)
    ticks = []
    for _ in range(40):
        ticks.append(loop.tick())
        clock.advance(loop.period_ns)
    assert all(t.vision.status == "tracked" for t in ticks[:30])
    assert all(t.sent for t in ticks[5:30])  # five fresh frames, then plans go out
    assert ticks[35].vision.source_ended and not ticks[35].sent
    assert any(e.kind == "source_ended" for t in ticks for e in t.events)
    assert len(ticks[29].world.home) == 5


class _StallingCamera:
    """A camera device (the one thing that cannot exist here): frames until told to stall."""

    def __init__(self, image: np.ndarray) -> None:
        self.image, self.seq = image, 0
        self.flowing = threading.Event()
        self.flowing.set()

    def read(self) -> CapturedFrame | None:
        self.flowing.wait()
        self.seq += 1
        return CapturedFrame(self.seq, self.seq * 16_666_667, self.image)

    def close(self) -> None:
        self.flowing.set()


def test_a_stalled_camera_is_reported_without_blocking_the_loop() -> None:
    camera = _StallingCamera(np.zeros((4, 4, 3), np.uint8))
    source = CameraSource(camera, "camera 9", wait_s=0.02)
    try:
        assert source.read().image is not None
        camera.flowing.clear()
        source.read()  # the frame that was in flight
        stalled = source.read()
        assert stalled.image is None and "stalled" in (stalled.error or "")
        camera.flowing.set()
        assert source.read().image is not None
    finally:
        source.close()


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("webcam", "expected sim, camera:N"),
        ("camera:front", "device number"),
        ("video:", "expected"),
        ("sim:1", "expected"),
    ],
)
def test_bad_source_specs_are_named(text: str, why: str) -> None:
    with pytest.raises(UserError, match=why):
        parse_source(text)


@pytest.mark.parametrize(
    ("args", "why"),
    [
        (
            ["--source", "frames:/no/such/folder", "--calibration", "{calibration}"],
            "no such folder",
        ),
        (["--source", "video:/no/such.mp4", "--calibration", "{calibration}"], "no such file"),
        (["--source", "frames:{folder}"], "needs --calibration"),
        (["--source", "frames:{folder}", "--calibration", "{calibration}"], "--radio sim"),
        (["--port", "70000"], "port"),
        (["--token", "short"], "token"),
        (["--initial", "/no/such.json"], "initial"),
    ],
)
def test_serve_refuses_bad_input_in_one_line(
    recorded: tuple[Path, Path, Path],
    capsys: pytest.CaptureFixture[str],
    args: list[str],
    why: str,
) -> None:
    folder, calibration, _ = recorded
    filled = [a.format(folder=folder, calibration=calibration) for a in args]
    assert main(["serve", "--no-record", "--port", "0", *filled]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("maps-console: error:") and why in err and "\n" not in err


def test_settings_come_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MAPS_CONSOLE_TOKEN", "from-the-environment")
    monkeypatch.setenv("MAPS_CONSOLE_PORT", "8123")
    settings = ConsoleSettings().with_token()
    assert settings.token == "from-the-environment"
    assert settings.dashboard_url() == "http://127.0.0.1:8123/?token=from-the-environment"
    assert len(ConsoleSettings(token="").with_token().token) >= 20

"""Frame sources for the loop (DESIGN.md §3 ``--source``): simulator, camera, video, folder,
league vision.

The simulator source is the embedded default (``server.console.sim_source``). A camera is read
in its own thread, latest wins, so a stalled camera never blocks the loop. League vision
(``ssl:[GROUP:]PORT``) is ``server.league.source.LeagueSource``: detections, not images.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from pathlib import Path

from server.console.controls import LoopSource
from server.console.sim_source import SimSource
from server.errors import UserError
from server.league.net import REFEREE_GROUP, VISION_GROUP, VISION_PORT, parse_endpoint
from server.league.source import LeagueSource
from server.league.view import TeamColour
from server.sim.camera import SimCamera
from server.vision.calibration import Calibration, load_calibration
from server.vision.sources import CapturedFrame, FolderSource, FrameSource, VideoSource

SOURCE_KINDS = ("sim", "camera", "video", "frames", "ssl")
CAMERA_WAIT_S = 0.1
"""How long the loop waits for a camera frame before it reports the camera as stalled."""


@dataclass(frozen=True, slots=True)
class SourceSpec:
    kind: str
    arg: str = ""

    def __post_init__(self) -> None:
        if self.kind not in SOURCE_KINDS:
            raise ValueError(f"unknown source kind {self.kind!r}")

    def __str__(self) -> str:
        return self.kind if self.kind == "sim" else f"{self.kind}:{self.arg}"


def parse_source(text: str) -> SourceSpec:
    """``sim``, ``camera:N``, ``video:PATH``, ``frames:DIR`` or ``ssl[:[GROUP:]PORT]``;
    UserError naming the problem."""
    kind, sep, arg = text.partition(":")
    if kind == "sim" and not sep:
        return SourceSpec("sim")
    if kind == "ssl":
        vision = parse_endpoint(arg or str(VISION_PORT), VISION_GROUP, f"--source {text!r}")
        return SourceSpec("ssl", str(vision))
    if kind not in SOURCE_KINDS or kind == "sim" or not arg:
        raise UserError(
            f"--source {text!r}: expected sim, camera:N, video:PATH, frames:DIR or ssl:[GROUP:]PORT"
        )
    if kind == "camera" and not arg.isdigit():
        raise UserError(f"--source {text!r}: the camera must be a device number (camera:0)")
    return SourceSpec(kind, arg)


class FileSource:
    """A video file or a frame folder, paced by the loop at the file's rate."""

    paced = True

    def __init__(self, inner: FrameSource, name: str) -> None:
        self.inner, self.name = inner, name

    def read(self) -> CapturedFrame | None:
        return self.inner.read()

    def close(self) -> None:
        self.inner.close()


class CameraSource:
    """A camera read in its own thread; ``read`` gives the newest frame not yet taken.

    When no new frame comes within ``wait_s``, ``read`` reports the camera as stalled (a frame
    with ``error`` and no image), so the loop keeps its own rhythm and can halt the robots.
    """

    paced = False

    def __init__(self, inner: FrameSource, name: str, *, wait_s: float = CAMERA_WAIT_S) -> None:
        self.inner, self.name, self.wait_s = inner, name, wait_s
        self._cond = threading.Condition()
        self._latest: CapturedFrame | None = None
        self._stop = False
        self._stalls = 0
        self._thread = threading.Thread(target=self._run, name=f"capture {name}", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop:
            try:
                frame = self.inner.read()
            except Exception as error:  # a driver fault must not end capture
                frame = CapturedFrame(-1, time.monotonic_ns(), None, f"{self.name}: {error}")
                time.sleep(self.wait_s)
            if frame is None:
                time.sleep(self.wait_s)
                continue
            with self._cond:
                self._latest = frame
                self._cond.notify_all()

    def read(self) -> CapturedFrame:
        with self._cond:
            self._cond.wait_for(lambda: self._latest is not None or self._stop, self.wait_s)
            frame, self._latest = self._latest, None
        if frame is None:
            self._stalls += 1
            message = f"{self.name}: no frame for {self.wait_s * 1000:.0f} ms (stalled?)"
            return CapturedFrame(-1, time.monotonic_ns(), None, message, self.name)
        return frame

    def close(self) -> None:
        with self._cond:
            self._stop = True
            self._cond.notify_all()
        self._thread.join(2.0)
        self.inner.close()


def open_source(
    spec: SourceSpec,
    *,
    fps: float = 60.0,
    calibration: Path | None = None,
    opponents: str = "stationary",
    profile: str = "modern",
    seed: int = 0,
    team: str = "yellow",
    referee: str | None = None,
    interface: str = "0.0.0.0",
) -> tuple[LoopSource, Calibration]:
    """The source for ``spec`` and the calibration its frames need (league vision needs none:
    it gets the simulator camera's, which only the calibration page would show)."""
    if referee is not None and spec.kind != "ssl":
        raise UserError("--referee drives the team from league vision: it needs --source ssl")
    if spec.kind == "sim":
        sim = SimSource(fps=fps, opponents=opponents, seed=seed, profile=profile)
        return sim, sim.calibration()
    if spec.kind == "ssl":
        league = LeagueSource(
            parse_endpoint(spec.arg, VISION_GROUP, "--source ssl"),
            TeamColour(team),
            referee=None
            if referee is None
            else parse_endpoint(referee, REFEREE_GROUP, "--referee"),
            interface=interface,
        )
        return league, SimCamera().calibration()
    if calibration is None:
        raise UserError(f"--source {spec}: needs --calibration FILE.json for this camera")
    calib = load_calibration(calibration)
    if spec.kind == "frames":
        return FileSource(FolderSource(spec.arg, fps=fps), f"frames {spec.arg}"), calib
    if spec.kind == "video":
        return FileSource(VideoSource(spec.arg), f"video {spec.arg}"), calib
    camera = VideoSource(int(spec.arg))
    return CameraSource(camera, f"camera {spec.arg}"), calib

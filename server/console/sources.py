"""Frame sources for the loop (DESIGN.md §3 ``--source``): simulator, camera, video, folder.

The simulator source is the embedded default: the live simulator (``server.sim.live``) steps in
lockstep with the loop, its camera renders the true world, and the real vision reads the frames;
the radio bytes go back to its robots' firmware. A camera is read in its own thread, latest wins,
so a stalled camera never blocks the loop.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from server.errors import UserError
from server.radio.pipe import PipeLink
from server.radio.stats import RadioStats
from server.sim.camera import SimCamera
from server.sim.engine import MatchConfig
from server.sim.live import Simulator
from server.sim.opponents import LAYOUTS
from server.vision.calibration import Calibration, load_calibration
from server.vision.sources import CapturedFrame, FolderSource, FrameSource, VideoSource
from server.world import Plan, WorldState

SOURCE_KINDS = ("sim", "camera", "video", "frames")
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
    """``sim``, ``camera:N``, ``video:PATH`` or ``frames:DIR``; UserError naming the problem."""
    kind, sep, arg = text.partition(":")
    if kind == "sim" and not sep:
        return SourceSpec("sim")
    if kind not in SOURCE_KINDS or kind == "sim" or not arg:
        raise UserError(f"--source {text!r}: expected sim, camera:N, video:PATH or frames:DIR")
    if kind == "camera" and not arg.isdigit():
        raise UserError(f"--source {text!r}: the camera must be a device number (camera:0)")
    return SourceSpec(kind, arg)


class SimSource:
    """The live simulator seen through its own camera; one frame per ``read`` at ``fps``.

    Frame times run on their own counter (speed x frame period per frame), so they keep rising
    through resets and slow motion, and the tracker never sees time go backwards.
    """

    paced = True
    name = "sim"

    def __init__(self, *, fps: float = 60.0, opponents: str = "stationary", seed: int = 0) -> None:
        if opponents not in LAYOUTS:
            raise UserError(f"opponents {opponents!r}: choose from {', '.join(LAYOUTS)}")
        self.fps = fps
        self.camera = SimCamera()
        self.rng = np.random.default_rng(seed)
        self.seed = seed
        self.opponents = opponents
        self.on_restart: Callable[[], None] | None = None
        self.simulator = self._simulator()
        self.t_ns = 0
        self._seq = 0

    def _simulator(self) -> Simulator:
        config = MatchConfig(opponents=self.opponents)
        return Simulator(config, external_radio=True, seed=self.seed, on_restart=self._restarted)

    def _restarted(self) -> None:
        if self.on_restart is not None:
            self.on_restart()

    def calibration(self) -> Calibration:
        return self.camera.calibration()

    def truth(self) -> WorldState:
        return self.simulator.truth()

    @property
    def holding(self) -> bool:
        """The referee has stopped play for a restart: robots must stand still."""
        return self.simulator.match.hold_s > 0.0

    def read(self) -> CapturedFrame:
        period_s = 1.0 / self.fps
        self.simulator.advance(period_s)
        self.t_ns += round(period_s * self.simulator.speed * 1e9)
        image = self.camera.render(self.truth(), self.rng)
        seq = self._seq
        self._seq += 1
        return CapturedFrame(seq, self.t_ns, image, None, "sim camera")

    def radio_write(self, data: bytes) -> None:
        self.simulator.radio_write(data)

    def reset(self, seed: int | None = None) -> None:
        if seed is not None:
            self.seed = seed
        self.simulator.reset(self.seed)

    def set_opponents(self, preset: str) -> None:
        """A new match against ``preset`` (the simulator's layout is fixed per match)."""
        if preset not in LAYOUTS:
            raise ValueError(f"opponents {preset!r}: choose from {', '.join(LAYOUTS)}")
        speed = self.simulator.speed
        self.opponents = preset
        self.simulator = self._simulator()
        self.simulator.speed = speed

    def close(self) -> None:
        return None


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


LoopSource = SimSource | FileSource | CameraSource


def open_source(
    spec: SourceSpec,
    *,
    fps: float = 60.0,
    calibration: Path | None = None,
    opponents: str = "stationary",
    seed: int = 0,
) -> tuple[LoopSource, Calibration]:
    """The source for ``spec`` and the calibration its frames need."""
    if spec.kind == "sim":
        sim = SimSource(fps=fps, opponents=opponents, seed=seed)
        return sim, sim.calibration()
    if calibration is None:
        raise UserError(f"--source {spec}: needs --calibration FILE.json for this camera")
    calib = load_calibration(calibration)
    if spec.kind == "frames":
        return FileSource(FolderSource(spec.arg, fps=fps), f"frames {spec.arg}"), calib
    if spec.kind == "video":
        return FileSource(VideoSource(spec.arg), f"video {spec.arg}"), calib
    camera = VideoSource(int(spec.arg))
    return CameraSource(camera, f"camera {spec.arg}"), calib


class SimRadio:
    """The radio to the simulated robots: a real ``PipeLink`` (real v1 frame bytes) whose far end
    is the simulator's firmware. ``pump`` carries the bytes on the air to the robots."""

    def __init__(self, sim: SimSource, link: PipeLink | None = None) -> None:
        self.sim = sim
        self.link = PipeLink() if link is None else link

    def send(self, plan: Plan, world: WorldState) -> None:
        self.link.send(plan, world)

    def halt(self) -> None:
        self.link.halt()

    def stats(self) -> RadioStats:
        return self.link.stats()

    def pump(self) -> bytes:
        data = self.link.read()
        if data:
            self.sim.radio_write(data)
        return data

    def close(self) -> None:
        self.link.close()
        self.pump()

"""The vision pipeline: one camera frame in, the tracked world out (paper sections 2.2-2.3).

The console's loop makes one ``VisionPipeline`` per camera and calls it once per frame::

    pipeline = VisionPipeline(calibration, initial=start_world)
    result = pipeline.process(frame_bgr, t_ns)   # never raises for a bad frame
    result.world        # WorldState: ids kept by tracking, roles, velocities, age_ns
    result.detections   # this frame's sightings (ball candidates, home, opponents)
    result.error        # None, or why the frame was not used ("frame is 640x480 but ...")
    result.status       # tracked / coasted (no usable frame) / ignored (out of order) / reset
    result.home_ages_ns # per home id: age in ns, or None when lost

Stages: classification and blobs (server.vision.blobs), identification
(server.vision.identify), tracking (server.vision.tracking).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from server.vision.blobs import BlobFinder
from server.vision.calibration import Calibration
from server.vision.identify import Detections, Identifier
from server.vision.tracking import FrameStatus, Tracker, TrackerParams
from server.world import WorldState


@dataclass(frozen=True, slots=True)
class VisionResult:
    world: WorldState
    detections: Detections
    t_ns: int
    status: FrameStatus
    error: str | None = None
    detect_us: float = 0.0
    """Wall time of classification, blobs and identification for this frame."""
    home_ages_ns: dict[int, int | None] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.error is None


class VisionPipeline:
    """Frames of one calibrated camera to a tracked world."""

    def __init__(
        self,
        calibration: Calibration,
        *,
        initial: WorldState | None = None,
        tracker_params: TrackerParams | None = None,
        step: int | None = None,
    ) -> None:
        """``step`` sets the sparse scan (None: from the marker size in pixels; 1: full frame)."""
        self.calibration = calibration
        self.identifier = Identifier(calibration)
        self.step = self.identifier.scan_step() if step is None else step
        self.finder = BlobFinder(calibration.profile, step=self.step)
        self.tracker = Tracker(initial, params=tracker_params)
        w, h = calibration.image_size
        self.detect(np.zeros((h, w, 3), dtype=np.uint8))  # load the kernels now, not mid-match

    def frame_error(self, frame: object) -> str | None:
        """Why a frame cannot be used, or None."""
        if frame is None:
            return "no frame"
        if not isinstance(frame, np.ndarray):
            return f"a frame must be an image array, got {type(frame).__name__}"
        if frame.dtype != np.uint8:
            return f"a frame must be 8-bit (uint8), got {frame.dtype}"
        if frame.ndim != 3 or frame.shape[2] != 3:
            return f"a frame must be a BGR colour image (h, w, 3), got shape {frame.shape}"
        w, h = self.calibration.image_size
        if frame.shape[:2] != (h, w):
            return f"frame is {frame.shape[1]}x{frame.shape[0]} but the calibration is for {w}x{h}"
        return None

    def detect(self, frame: np.ndarray) -> Detections:
        """Classification, blobs and identification of one valid frame (no tracking)."""
        return self.identifier.identify(self.finder.raw(np.ascontiguousarray(frame)))

    def process(self, frame: object, t_ns: int) -> VisionResult:
        if isinstance(t_ns, bool) or not isinstance(t_ns, int | np.integer) or t_ns < 0:
            return self._result(
                Detections(), -1, FrameStatus.IGNORED, f"bad timestamp {t_ns!r}", 0.0
            )
        t_ns = int(t_ns)
        error = self.frame_error(frame)
        detections = Detections()
        elapsed_us = 0.0
        if error is None:
            assert isinstance(frame, np.ndarray)
            start = time.perf_counter()
            try:
                detections = self.detect(frame)
            except Exception as problem:
                error = f"vision failed on this frame: {type(problem).__name__}: {problem}"
            elapsed_us = (time.perf_counter() - start) * 1e6
        status = self.tracker.update(t_ns, detections if error is None else None)
        if status is FrameStatus.IGNORED:
            last = self.tracker.t_ns
            error = error or f"frame at t_ns={t_ns} is not after the last one ({last}): ignored"
        return self._result(detections, t_ns, status, error, elapsed_us)

    def _result(
        self,
        detections: Detections,
        t_ns: int,
        status: FrameStatus,
        error: str | None,
        elapsed_us: float,
    ) -> VisionResult:
        return VisionResult(
            world=self.tracker.world(),
            detections=detections,
            t_ns=t_ns,
            status=status,
            error=error,
            detect_us=elapsed_us,
            home_ages_ns=self.tracker.home_ages_ns(),
        )

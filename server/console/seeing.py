"""The loop's eyes: frames from the source through the vision pipeline, and whether vision is
fresh enough to drive on.

No fresh frame for ``stale_after_ns`` makes vision stale (the robots halt); it is trusted again
after ``fresh_to_resume`` fresh frames in a row. Until the first fresh frames, it is stale. A
source fault or a missing image is a frame with an error, never an exception.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from server.console.controls import LeagueControls, LoopSource
from server.console.ticks import VisionHealth
from server.vision.calibration import Calibration
from server.vision.identify import Detections
from server.vision.pipeline import VisionPipeline, VisionResult
from server.vision.sources import CapturedFrame
from server.vision.tracking import FrameStatus, Tracker
from server.world import WorldState

EventSink = Callable[[str, str], None]


@dataclass
class VisionGate:
    stale_after_ns: int
    fresh_to_resume: int
    stale: bool = True
    last_fresh_ns: int | None = None
    fresh: int = 0
    """Fresh frames since vision went stale."""
    errors: int = 0
    source_ended: bool = False

    def restart(self) -> None:
        """Distrust vision until fresh frames come again (a reset, a fault)."""
        self.stale, self.fresh = True, 0

    def observe(self, result: VisionResult, now_ns: int) -> tuple[str, str] | None:
        """Count one frame's result; the event (kind, detail) when vision turns fresh or stale."""
        fresh = result.ok and result.status in (FrameStatus.TRACKED, FrameStatus.RESET)
        if not fresh:
            self.errors += 1
        if fresh:
            self.last_fresh_ns = now_ns
            if self.stale:
                self.fresh += 1
                if self.fresh >= self.fresh_to_resume:
                    self.stale, self.fresh = False, 0
                    return "vision_fresh", f"{self.fresh_to_resume} fresh frames"
        elif not self.stale and (
            self.last_fresh_ns is None or now_ns - self.last_fresh_ns > self.stale_after_ns
        ):
            self.restart()
            return "vision_stale", result.error or "no fresh frame"
        return None

    def health(self, result: VisionResult | None) -> VisionHealth:
        if result is None:
            return VisionHealth(
                "none", None, 0.0, 0, False, self.stale, self.fresh, self.errors, False
            )
        return VisionHealth(
            status=result.status.value,
            error=result.error,
            detect_us=result.detect_us,
            home_seen=sum(1 for age in result.home_ages_ns.values() if age == 0),
            ball_seen=result.world.ball is not None and result.world.ball.age_ns == 0,
            stale=self.stale,
            fresh_frames=self.fresh,
            frame_errors=self.errors,
            source_ended=self.source_ended,
        )


class Seeing:
    """Capture and see, for the loop's thread; ``event`` hears what the loop should log."""

    def __init__(
        self,
        source: LoopSource,
        calibration: Calibration,
        gate: VisionGate,
        event: EventSink,
        initial: WorldState | None = None,
        league: LeagueControls | None = None,
    ) -> None:
        self.source, self.gate, self._event = source, gate, event
        self.league = league
        self.pipeline = VisionPipeline(calibration, initial=initial)
        if league is not None:  # its tracks are the ones the loop shows and resets
            self.pipeline.tracker = league.tracker
        self.last_result: VisionResult | None = None
        self.latest_image: npt.NDArray[np.uint8] | None = None
        """The newest camera image, by reference (sources hand out a new array per frame), for
        the calibration page; it is encoded only when asked for."""

    def capture(self, now_ns: int) -> CapturedFrame | None:
        try:
            frame = self.source.read()
        except Exception as error:  # a driver fault is a missing frame, not the end
            return CapturedFrame(-1, now_ns, None, f"capture failed: {error}")
        if frame is not None and frame.image is not None:
            self.latest_image = frame.image
        if frame is None and not self.gate.source_ended:
            self.gate.source_ended = True
            self._event("source_ended", self.source.name)
        return frame

    def see(self, frame: CapturedFrame, now_ns: int) -> VisionResult:
        if self.league is not None:
            result = self.league.see()  # league vision: the packets were the sightings
        elif frame.image is None:
            # No image: keep the tracks as they are (a missing frame's time may come from
            # another clock than the camera's, and must not move the tracker's).
            tracker = self.pipeline.tracker
            result = VisionResult(
                tracker.world(),
                Detections(),
                frame.t_ns,
                FrameStatus.COASTED,
                frame.error or "no frame",
                home_ages_ns=tracker.home_ages_ns(),
            )
        else:
            result = self.pipeline.process(frame.image, frame.t_ns)
        change = self.gate.observe(result, now_ns)
        if change is not None:
            self._event(*change)
        self.last_result = result
        return result

    def world(self) -> WorldState:
        """The tracks as they stand (before the first frame, or while paused)."""
        return self.pipeline.tracker.world()

    def restart(self, world: WorldState | None) -> None:
        """Forget the tracks (from ``world``'s robots if given) and distrust vision for now."""
        if world is None:
            self.pipeline.tracker.reset()
        else:
            self.pipeline.tracker = Tracker(world, params=self.pipeline.tracker.params)
        self.last_result = None  # of the match before: a paused loop would keep showing it
        self.gate.restart()

    def use(self, pipeline: VisionPipeline) -> None:
        """Use ``pipeline`` (a new calibration or colour profile), keeping the tracks."""
        old = self.pipeline.calibration
        if pipeline.calibration.image_size != old.image_size:
            w, h = old.image_size
            raise ValueError(f"calibration is for another image size: this camera is {w}x{h}")
        pipeline.tracker = self.pipeline.tracker
        self.pipeline = pipeline

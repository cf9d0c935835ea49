"""Whether vision is fresh enough to drive on: the loop's staleness rule and vision's health.

No fresh frame for ``stale_after_ns`` makes vision stale (the robots halt); it is trusted again
after ``fresh_to_resume`` fresh frames in a row. Until the first fresh frames, it is stale.
"""

from __future__ import annotations

from dataclasses import dataclass

from server.console.ticks import VisionHealth
from server.vision.pipeline import VisionResult
from server.vision.tracking import FrameStatus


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

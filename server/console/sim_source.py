"""The built-in simulator as the loop's world: its camera is the frame source, its robots'
firmware is the far end of the radio pipe, and its controls are the loop's ``SimControls``.

The live simulator (``server.sim.live``) steps in lockstep with the loop's reads; its camera
renders the true world and the real vision reads the frames; the radio's bytes go to its
robots as they are written (``sim_radio``).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from server.console.ticks import SimStatus
from server.errors import UserError
from server.radio.pipe import PipeLink
from server.sim.camera import SimCamera
from server.sim.engine import RadioConfig
from server.sim.live import Simulator
from server.sim.opponents import LAYOUTS
from server.sim.profile import PROFILES
from server.vision.calibration import Calibration
from server.vision.sources import CapturedFrame
from server.world import Plan, WorldState


class SimSource:
    """The live simulator seen through its own camera; one frame per ``read`` at ``fps``.

    Frame times run on their own counter (speed x frame period per frame), so they keep rising
    through resets and slow motion, and the tracker never sees time go backwards.
    """

    paced = True
    name = "sim"

    def __init__(
        self,
        *,
        fps: float = 60.0,
        opponents: str = "stationary",
        seed: int = 0,
        profile: str = "modern",
    ) -> None:
        if opponents not in LAYOUTS:
            raise UserError(f"opponents {opponents!r}: choose from {', '.join(LAYOUTS)}")
        if profile not in PROFILES:
            raise UserError(f"profile {profile!r}: choose from {', '.join(PROFILES)}")
        self.profile = PROFILES[profile]
        self.fps = fps
        self.camera = SimCamera()
        self.rng = np.random.default_rng(seed)
        self.seed = seed
        self.opponents = opponents
        self.on_restart: Callable[[], None] | None = None
        # The radio writes from any thread (HALT from a request); stepping and swapping the
        # simulator happen in the loop's: the lock keeps bytes and steps apart.
        self._lock = threading.Lock()
        self.simulator = self._simulator()
        self.t_ns = 0
        self._seq = 0
        self._events_seen = 0

    def _simulator(self) -> Simulator:
        # The profile's robots and firmware; vision and the radio are the console's own here
        # (the camera at --fps, the radio link's pacing).
        config = replace(self.profile.match_config(self.opponents), radio=RadioConfig())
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
        return self.simulator.match.hold_s > 0.0

    def read(self) -> CapturedFrame:
        period_s = 1.0 / self.fps
        with self._lock:
            self.simulator.advance(period_s)
            truth = self.truth()
        self.t_ns += round(period_s * self.simulator.speed * 1e9)
        image = self.camera.render(truth, self.rng)
        seq = self._seq
        self._seq += 1
        return CapturedFrame(seq, self.t_ns, image, None, "sim camera")

    def radio_write(self, data: bytes) -> None:
        """Radio frame v1 bytes arriving at the simulated robots (safe from any thread)."""
        with self._lock:
            self.simulator.radio_write(data)

    def close(self) -> None:
        return None

    # --- SimControls ---------------------------------------------------------------------------

    def pause(self) -> None:
        self.simulator.pause()

    def resume(self) -> None:
        self.simulator.resume()

    def reset(self, seed: int | None = None) -> None:
        if seed is not None:
            self.seed = seed
        with self._lock:
            self.simulator.reset(self.seed)
        self._events_seen = 0

    def set_opponents(self, preset: str) -> None:
        """A new match against ``preset`` (the simulator's layout is fixed per match)."""
        if preset not in LAYOUTS:
            raise ValueError(f"opponents {preset!r}: choose from {', '.join(LAYOUTS)}")
        speed = self.simulator.speed
        self.opponents = preset
        with self._lock:
            self.simulator = self._simulator()
        self.simulator.speed = speed
        self._events_seen = 0

    def set_speed(self, speed: float) -> None:
        self.simulator.speed = speed

    def set_failure(self, robot_id: int, failed: bool) -> None:
        if failed:
            self.simulator.inject_failure(robot_id)
        else:
            self.simulator.repair(robot_id)

    def take_events(self) -> list[tuple[str, str]]:
        events = self.simulator.match.events
        new = [
            (str(event.value), f"at {clock_s:.1f} s")
            for clock_s, event in events[self._events_seen :]
        ]
        self._events_seen = len(events)
        return new

    def name_keeper(self, plan: Plan) -> None:
        with self._lock:
            self.simulator.match.name_keeper(plan)

    def status(self) -> SimStatus:
        sim = self.simulator
        match = sim.match
        return SimStatus(
            paused=sim.paused,
            speed=sim.speed,
            opponents=self.opponents,
            failed=tuple(sorted(match.failed)),
            clock_s=match.referee.clock_s,
            goals_for=match.metrics.goals_for,
            goals_against=match.metrics.goals_against,
            holding=self.holding,
            truth=self.truth(),
            locked_robots=match.metrics.locked_robots,
        )


def sim_radio(sim: SimSource) -> PipeLink:
    """The radio to the simulated robots: a real ``PipeLink`` (real v1 frame bytes) that hands
    every frame to the simulator's firmware as it is written."""
    return PipeLink(deliver=sim.radio_write)

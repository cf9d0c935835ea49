"""The operator's match control: start, pause, halt, reset, and the simulator's settings
(opposition, speed, failures), run in the loop's thread through ``call`` (HALT at once).

The match loop (``server.console.loop``) is a ``MatchControl``; these are its controls, apart
from the tick so each reads on its own. Without a simulator, its settings raise LookupError.
"""

from __future__ import annotations

from server.console.clock import Clock
from server.console.controls import SimControls
from server.console.runner import Ticker
from server.console.seeing import Seeing
from server.console.ticks import RunState, SimStatus
from server.maps.planner import Planner
from server.radio.interface import RadioLink


class MatchControl(Ticker):
    radio: RadioLink
    sim: SimControls | None
    planner: Planner
    seeing: Seeing
    clock: Clock
    state: RunState
    coordination: bool
    _last_halt_ns: int | None
    _look_once: bool

    def _event(self, kind: str, detail: str = "") -> None:
        """Log an event of this tick (the loop keeps them)."""
        raise NotImplementedError

    def halt_now(self, reason: str) -> None:
        """Stop every robot at once (thread-safe), then hold them until ``start``."""
        self.radio.halt()
        self.call(lambda: self._set_state(RunState.HALTED, reason))

    def start(self) -> None:
        self._set_state(RunState.RUNNING, "start")
        if self.sim is not None:
            self.sim.resume()

    def pause(self) -> None:
        self._set_state(RunState.PAUSED, "pause")
        if self.sim is not None:
            self.sim.pause()

    def reset(self, seed: int | None = None) -> None:
        self.planner.reset()
        if self.sim is not None:
            self.sim.reset(seed)
        self.seeing.restart(None if self.sim is None else self.sim.truth())
        self._look_once = True  # one frame even if paused: the viewers see the new kick-off
        self._event("reset", "" if seed is None else f"seed {seed}")

    def set_opponents(self, preset: str) -> None:
        sim = self._need_sim("opponents")
        sim.set_opponents(preset)
        self.planner.reset()
        self.seeing.restart(sim.truth())
        self._look_once = True
        self._event("opponents", preset)

    def set_speed(self, speed: float) -> None:
        self._need_sim("speed").set_speed(speed)

    def set_coordination(self, on: bool) -> None:
        self.coordination = on
        self.planner.reset()
        self._event("coordination", "on" if on else "off")

    def set_failure(self, robot_id: int, failed: bool) -> None:
        self._need_sim("failure injection").set_failure(robot_id, failed)
        self._event("failure" if failed else "repair", f"robot {robot_id}")

    def sim_status(self) -> SimStatus | None:
        return None if self.sim is None else self.sim.status()

    def _need_sim(self, what: str) -> SimControls:
        if self.sim is None:
            raise LookupError(f"{what} needs the simulator (--source sim)")
        return self.sim

    def _set_state(self, state: RunState, reason: str) -> None:
        if state is not RunState.RUNNING:
            self.radio.halt()
            self._last_halt_ns = self.clock.now_ns()
        if state is not self.state:
            self._event(state.value, reason)
        self.state = state

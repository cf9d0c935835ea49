"""The match loop: the one place where the stages meet (DESIGN.md §1, STYLE.md 2).

Each tick: read a frame -> vision -> world -> plan -> radio -> record -> publish, timed per
stage. It owns the devices in its own thread (``Ticker``) and survives a bad frame, a stalled
camera or a lost radio; stale vision (``VisionGate``) halts the robots. Operators' requests
(parameters, ``MatchControl``) run at the start of the next tick, so the loop's state is only
ever touched by its own thread. It cannot tell the simulator from the field: a simulated world
is only the ``SimControls`` it may hold, league vision with its referee the ``LeagueControls``
(whose gate may halt the robots or restrain the plan), and the radio is any ``RadioLink``.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from server.console.clock import Clock, MonotonicClock
from server.console.controls import LeagueControls, LoopSource, SimControls, WorldOut
from server.console.match_control import MatchControl
from server.console.param_log import ParamLog
from server.console.seeing import Seeing, VisionGate
from server.console.ticks import LoopEvent, Publisher, RunState, Tick, TickRecorder
from server.console.timings import StageTimings
from server.maps.control_arm import control_arm_plan
from server.maps.health import health_events
from server.maps.params import DEFAULT_PARAMS, Params
from server.maps.planner import Inspection, Planner
from server.radio.interface import RadioLink
from server.vision.calibration import Calibration
from server.vision.pipeline import VisionPipeline
from server.world import Plan, WorldState

NS_PER_MS = 1_000_000
HALT_REPEAT_NS = 100_000_000
"""While the robots must stand still, HALT_ALL goes out again every 100 ms (a radio is lossy)."""
EVENTS_KEPT = 20


class MatchLoop(MatchControl):
    """One match: a source, the vision pipeline, the planner and a radio, joined tick by tick."""

    def __init__(
        self,
        source: LoopSource,
        calibration: Calibration,
        radio: RadioLink,
        *,
        sim: SimControls | None = None,
        league: LeagueControls | None = None,
        world_out: WorldOut | None = None,
        planner: Planner | None = None,
        clock: Clock | None = None,
        publisher: Publisher | None = None,
        recorder: TickRecorder | None = None,
        initial: WorldState | None = None,
        fps: float = 60.0,
        stale_after_ms: float = 250.0,
        fresh_to_resume: int = 5,
    ) -> None:
        super().__init__()
        self.source, self.radio, self.sim = source, radio, sim
        self.league, self.world_out = league, world_out
        self.planner = Planner() if planner is None else planner
        self.clock: Clock = MonotonicClock() if clock is None else clock
        self.publisher, self.recorder = publisher, recorder
        self.period_ns = round(1e9 / fps)
        if initial is None and sim is not None:
            initial = sim.truth()
        gate = VisionGate(round(stale_after_ms * NS_PER_MS), fresh_to_resume)
        self.seeing = Seeing(source, calibration, gate, self._event, initial, league)
        if sim is not None:
            sim.on_restart = self.planner.reset
        self.state = RunState.RUNNING
        self.coordination = True
        self.timings = StageTimings()
        self.latest: Tick | None = None
        self.seq = 0
        self.errors = 0
        self.last_error: str | None = None
        self.params_changed = ParamLog()
        self._last_halt_ns: int | None = None
        self._recent: deque[LoopEvent] = deque(maxlen=EVENTS_KEPT)
        self._tick_events: list[LoopEvent] = []
        self._last_planned: Plan | None = None
        """The planner's last plan, for the health and role changes the next one makes."""

    # --- what other threads read or ask for ------------------------------------------------------

    @property
    def paced(self) -> bool:
        return self.source.paced

    @property
    def params(self) -> Params:
        return self.planner.params

    @property
    def pipeline(self) -> VisionPipeline:
        return self.seeing.pipeline

    @property
    def calibration(self) -> Calibration:
        return self.seeing.pipeline.calibration

    @property
    def latest_image(self) -> npt.NDArray[np.uint8] | None:
        return self.seeing.latest_image

    def recent_events(self) -> list[LoopEvent]:
        return list(self._recent)

    def stop(self, timeout_s: float = 2.0) -> None:
        """Stop ticking, halt the robots, release the devices (idempotent)."""
        self.stop_thread(timeout_s)
        self.radio.close()
        self.source.close()
        if self.world_out is not None:
            self.world_out.close()

    # --- changes, run in the loop's thread through ``call`` ---------------------------------------

    def update_params(
        self, changes: Mapping[str, float], by: str, *, from_defaults: bool = False
    ) -> Params:
        """The one way the weights change (REST, reset, presets, the 3D view's sliders):
        ``changes`` applied to the current weights (or to the defaults), all or nothing, logged
        with who asked (``by``) and recorded. A bad value raises ParamError (a ValueError)
        naming it, and nothing changes."""
        old = self.planner.params
        params = (DEFAULT_PARAMS if from_defaults else old).updated(changes)
        self.planner.params = params
        now_ns = self.clock.now_ns()
        self.params_changed.add(old, params, now_ns, by)
        if self.recorder is not None:
            self.recorder.record_params(now_ns, params, dict(changes), by)
        self._event("params", f"{by}: {', '.join(sorted(changes)) or 'all to defaults'}")
        return params

    def apply_pipeline(self, pipeline: VisionPipeline, by: str) -> None:
        """Use ``pipeline`` (built outside the loop for a new calibration or colour profile)
        from now on, keeping the tracks."""
        self.seeing.use(pipeline)
        self._event("calibration", by)

    def _event(self, kind: str, detail: str = "") -> None:
        event = LoopEvent(self.clock.now_ns(), kind, detail)
        self._tick_events.append(event)
        self._recent.append(event)

    # --- one tick --------------------------------------------------------------------------------

    def tick_failed(self, error: Exception) -> None:
        self.errors += 1
        self.last_error = f"{type(error).__name__}: {error}"
        self.radio.halt()
        self.seeing.gate.restart()

    def tick(self) -> Tick:
        start_ns = self.clock.now_ns()
        self._tick_events = []
        self.run_pending()
        seeing = self.seeing
        t0 = time.perf_counter_ns()
        frame = None if self.state is RunState.PAUSED else seeing.capture(start_ns)
        t1 = time.perf_counter_ns()
        result = seeing.see(frame, start_ns) if frame is not None else seeing.last_result
        t2 = time.perf_counter_ns()
        world = result.world if result is not None else seeing.world()
        plan: Plan | None = None
        fields: Inspection | None = None
        memory_in = self.planner.memory
        if frame is not None and result is not None:
            plan, fields = self._plan(world)
            if plan is not None and self.league is not None:
                plan = self.league.restrain(plan, world)
        t3 = time.perf_counter_ns()
        sent = self._send(plan, world, start_ns)
        radio_tx = self.radio.written()
        t4 = time.perf_counter_ns()
        for controls in (self.sim, self.league):
            if controls is not None:
                for kind, detail in controls.take_events():
                    self._event(kind, detail)
        if self.recorder is not None:
            for alarm in self.recorder.take_alarms():
                self._event(alarm.kind, alarm.detail)
        tick = Tick(
            seq=self.seq,
            t_ns=start_ns,
            world=world,
            plan=plan,
            sent=sent,
            state=self.state,
            coordination=self.coordination,
            vision=seeing.gate.health(result),
            timings=self.timings.stats()
            if self.seq % 10 == 0 or self.latest is None
            else self.latest.timings,
            loop_hz=self.timings.rate_hz(),
            radio=self.radio.stats(),
            params=self.planner.params,
            sim=self.sim_status(),
            fields=fields,
            events=tuple(self._tick_events),
            radio_tx=radio_tx,
            memory=memory_in,
        )
        if self.recorder is not None:
            self.recorder.record_tick(tick)
        if self.world_out is not None and frame is not None and result is not None:
            self.world_out.send(world, start_ns)
        t5 = time.perf_counter_ns()
        self.latest = tick
        if self.publisher is not None:
            self.publisher.publish(tick)
        t6 = time.perf_counter_ns()
        stages = (("capture", t0, t1), ("vision", t1, t2), ("plan", t2, t3), ("radio", t3, t4))
        us = {name: (b - a) / 1e3 for name, a, b in stages}
        us.update(record=(t5 - t4) / 1e3, publish=(t6 - t5) / 1e3, total=(t6 - t0) / 1e3)
        self.timings.add(start_ns, us)
        self.seq += 1
        return tick

    def _plan(self, world: WorldState) -> tuple[Plan | None, Inspection | None]:
        try:
            if not self.coordination:
                return control_arm_plan(world), None
            inspect = self.publisher.wanted_fields() if self.publisher is not None else False
            plan = self.planner.step(world, inspect=inspect)
            for kind, detail in health_events(self._last_planned, plan):
                self._event(kind, detail)
            self._last_planned = plan
            return plan, self.planner.last_fields
        except Exception as error:  # a planner fault halts the robots, not the console
            self._event("planner_error", f"{type(error).__name__}: {error}")
            return None, None

    def _send(self, plan: Plan | None, world: WorldState, now_ns: int) -> bool:
        gate = self.seeing.gate
        holding = (self.sim is not None and self.sim.holding) or (
            self.league is not None and self.league.halted
        )
        go = self.state is RunState.RUNNING and not (gate.stale or holding or gate.source_ended)
        if go and plan is not None:
            self.radio.send(plan, world)
            if self.sim is not None:
                self.sim.name_keeper(plan)
            self._last_halt_ns = None
            return True
        if self._last_halt_ns is None or now_ns - self._last_halt_ns >= HALT_REPEAT_NS:
            self.radio.halt()
            self._last_halt_ns = now_ns
        return False

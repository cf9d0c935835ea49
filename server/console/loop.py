"""The match loop: the one place where the stages meet (DESIGN.md §1, STYLE.md 2).

Each tick: read a frame -> vision -> world -> plan -> radio -> record -> publish, timed per
stage. It owns the devices in its own thread and survives a bad frame, a stalled camera or a
lost radio; stale vision (no fresh frame for 250 ms) halts the robots until 5 fresh frames have
come. Operators' requests (parameters, match control) are queued and applied at the start of the
next tick, so the loop's state is only ever touched by its own thread.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from server.console.clock import Clock, MonotonicClock
from server.console.sources import LoopSource, SimRadio, SimSource
from server.console.ticks import (
    LoopEvent,
    ParamChange,
    Publisher,
    RunState,
    SimStatus,
    Tick,
    TickRecorder,
    VisionHealth,
)
from server.console.timings import StageTimings
from server.maps.params import PARAM_SPECS, Params
from server.maps.planner import Inspection, Planner
from server.radio.interface import RadioLink
from server.sim.engine import control_arm_plan
from server.vision.calibration import Calibration
from server.vision.identify import Detections
from server.vision.pipeline import VisionPipeline, VisionResult
from server.vision.sources import CapturedFrame
from server.vision.tracking import FrameStatus, Tracker
from server.world import Plan, WorldState

NS_PER_MS = 1_000_000
HALT_REPEAT_NS = 100_000_000
"""While the robots must stand still, HALT_ALL goes out again every 100 ms (a radio is lossy)."""
EVENTS_KEPT = 20
PARAM_LOG_KEPT = 200


@dataclass
class _Stale:
    stale: bool = True
    """Until the first fresh frames arrive, the robots wait."""
    last_fresh_ns: int | None = None
    fresh: int = 0
    errors: int = 0
    last_halt_ns: int | None = None
    source_ended: bool = False
    events_seen: int = 0
    recent: deque[LoopEvent] = field(default_factory=lambda: deque(maxlen=EVENTS_KEPT))


class MatchLoop:
    """One match: a source, the vision pipeline, the planner and a radio, joined tick by tick."""

    def __init__(
        self,
        source: LoopSource,
        calibration: Calibration,
        radio: RadioLink | SimRadio,
        *,
        planner: Planner | None = None,
        clock: Clock | None = None,
        publisher: Publisher | None = None,
        recorder: TickRecorder | None = None,
        initial: WorldState | None = None,
        fps: float = 60.0,
        stale_after_ms: float = 250.0,
        fresh_to_resume: int = 5,
    ) -> None:
        self.source = source
        self.radio = radio
        self.planner = Planner() if planner is None else planner
        self.clock: Clock = MonotonicClock() if clock is None else clock
        self.publisher = publisher
        self.recorder = recorder
        self.period_ns = round(1e9 / fps)
        self.stale_after_ns = round(stale_after_ms * NS_PER_MS)
        self.fresh_to_resume = fresh_to_resume
        self.sim = source if isinstance(source, SimSource) else None
        if initial is None and self.sim is not None:
            initial = self.sim.truth()
        self.pipeline = VisionPipeline(calibration, initial=initial)
        self._initial = initial
        if self.sim is not None:
            self.sim.on_restart = self.planner.reset
        self.state = RunState.RUNNING
        self.coordination = True
        self.timings = StageTimings()
        self.latest: Tick | None = None
        self.seq = 0
        self.errors = 0
        self.last_error: str | None = None
        self._v = _Stale()
        self._pending: deque[tuple[Callable[[], Any], Future[Any]]] = deque()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._tick_events: list[LoopEvent] = []
        self._last_result: VisionResult | None = None
        self.latest_image: npt.NDArray[np.uint8] | None = None
        """The newest camera image, by reference (sources hand out a new array per frame), for
        the calibration page; it is encoded only when asked for."""
        self.param_log: deque[ParamChange] = deque(maxlen=PARAM_LOG_KEPT)
        self.param_rev = 0

    # --- requests from other threads -------------------------------------------------------------

    def call(self, fn: Callable[[], Any]) -> Future[Any]:
        """Run ``fn`` in the loop's thread at the start of the next tick; its result or error
        comes back through the future."""
        future: Future[Any] = Future()
        with self._lock:
            self._pending.append((fn, future))
        return future

    def halt_now(self, reason: str) -> None:
        """Stop every robot at once (thread-safe), then hold them until ``start``."""
        self.radio.halt()
        self.call(lambda: self._set_state(RunState.HALTED, reason))

    @property
    def params(self) -> Params:
        return self.planner.params

    def set_params(self, params: Params, changes: dict[str, float], by: str) -> Future[Any]:
        """Use ``params`` from the next tick on (thread-safe)."""
        return self.call(lambda: self.apply_params(params, changes, by))

    def apply_params(self, params: Params, changes: dict[str, float], by: str) -> None:
        """Use ``params`` from now on; call in the loop's thread. Recorded with who asked."""
        old = self.planner.params
        diff = {
            spec.name: (float(getattr(old, spec.name)), float(getattr(params, spec.name)))
            for spec in PARAM_SPECS
            if getattr(old, spec.name) != getattr(params, spec.name)
        }
        self.planner.params = params
        if diff:  # the change log lists real changes only
            self.param_rev += 1
            self.param_log.append(ParamChange(self.param_rev, self.clock.now_ns(), by, diff))
        if self.recorder is not None:
            self.recorder.record_params(self.clock.now_ns(), params, changes, by)
        self._event("params", f"{by}: {', '.join(sorted(changes)) or 'all to defaults'}")

    @property
    def calibration(self) -> Calibration:
        return self.pipeline.calibration

    def apply_pipeline(self, pipeline: VisionPipeline, by: str) -> None:
        """Use ``pipeline`` (built outside the loop for a new calibration or colour profile)
        from now on, keeping the tracks; call in the loop's thread."""
        old = self.pipeline.calibration
        if pipeline.calibration.image_size != old.image_size:
            w, h = old.image_size
            raise ValueError(f"calibration is for another image size: this camera is {w}x{h}")
        pipeline.tracker = self.pipeline.tracker
        self.pipeline = pipeline
        self._event("calibration", by)

    # --- match control (run in the loop thread through ``call``) ---------------------------------

    def start(self) -> None:
        self._set_state(RunState.RUNNING, "start")
        if self.sim is not None:
            self.sim.simulator.resume()

    def pause(self) -> None:
        self._set_state(RunState.PAUSED, "pause")
        if self.sim is not None:
            self.sim.simulator.pause()

    def reset(self, seed: int | None = None) -> None:
        self.planner.reset()
        if self.sim is not None:
            self.sim.reset(seed)
            self._restart_tracking(self.sim.truth())
        else:
            self.pipeline.tracker.reset()
        self._v.stale, self._v.fresh, self._v.events_seen = True, 0, 0
        self._event("reset", "" if seed is None else f"seed {seed}")

    def set_opponents(self, preset: str) -> None:
        sim = self._need_sim("opponents")
        sim.set_opponents(preset)
        self.planner.reset()
        self._restart_tracking(sim.truth())
        self._v.stale, self._v.fresh, self._v.events_seen = True, 0, 0
        self._event("opponents", preset)

    def set_speed(self, speed: float) -> None:
        self._need_sim("speed").simulator.speed = speed

    def set_coordination(self, on: bool) -> None:
        self.coordination = on
        self.planner.reset()
        self._event("coordination", "on" if on else "off")

    def set_failure(self, robot_id: int, failed: bool) -> None:
        sim = self._need_sim("failure injection")
        if failed:
            sim.simulator.inject_failure(robot_id)
        else:
            sim.simulator.repair(robot_id)
        self._event("failure" if failed else "repair", f"robot {robot_id}")

    def _need_sim(self, what: str) -> SimSource:
        if self.sim is None:
            raise LookupError(f"{what} needs the simulator (--source sim)")
        return self.sim

    def _restart_tracking(self, world: WorldState) -> None:
        self.pipeline.tracker = Tracker(world, params=self.pipeline.tracker.params)

    def _set_state(self, state: RunState, reason: str) -> None:
        if state is not RunState.RUNNING:
            self.radio.halt()
            self._v.last_halt_ns = self.clock.now_ns()
        if state is not self.state:
            self._event(state.value, reason)
        self.state = state

    def _event(self, kind: str, detail: str = "") -> None:
        event = LoopEvent(self.clock.now_ns(), kind, detail)
        self._tick_events.append(event)
        self._v.recent.append(event)

    def recent_events(self) -> list[LoopEvent]:
        return list(self._v.recent)

    # --- the thread ------------------------------------------------------------------------------

    def start_thread(self) -> None:
        if self._thread is not None:
            return
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="match loop", daemon=True)
        self._thread.start()

    def stop(self, timeout_s: float = 2.0) -> None:
        """Stop ticking, halt the robots, release the devices (idempotent)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
            self._thread = None
        self.radio.close()
        self.source.close()

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _run(self) -> None:
        next_ns = self.clock.now_ns()
        while not self._stop.is_set():
            try:
                self.tick()
            except Exception as error:  # the loop must outlive any one bad tick
                self.errors += 1
                self.last_error = f"{type(error).__name__}: {error}"
                self.radio.halt()
                self._v.stale, self._v.fresh = True, 0
            now_ns = self.clock.now_ns()
            if not self.source.paced:
                next_ns = now_ns
                continue
            next_ns += self.period_ns
            if next_ns < now_ns - self.period_ns:  # fell behind: do not burst to catch up
                next_ns = now_ns
            self.clock.wait_until(next_ns, self._stop)

    def _apply_pending(self) -> None:
        with self._lock:
            pending, self._pending = self._pending, deque()
        for fn, future in pending:
            try:
                future.set_result(fn())
            except Exception as error:
                future.set_exception(error)

    # --- one tick --------------------------------------------------------------------------------

    def tick(self) -> Tick:
        start_ns = self.clock.now_ns()
        self._tick_events = []
        self._apply_pending()
        us: dict[str, float] = {}
        t0 = time.perf_counter_ns()
        frame = None if self.state is RunState.PAUSED else self._capture()
        t1 = time.perf_counter_ns()
        result = self._see(frame, start_ns) if frame is not None else self._last_result
        t2 = time.perf_counter_ns()
        world = result.world if result is not None else self._blank_world()
        plan: Plan | None = None
        fields: Inspection | None = None
        memory_in = self.planner.memory
        if frame is not None and result is not None:
            plan, fields = self._plan(world)
        t3 = time.perf_counter_ns()
        sent = self._send(plan, world, start_ns)
        radio_tx = self.radio.pump() if isinstance(self.radio, SimRadio) else b""
        t4 = time.perf_counter_ns()
        us.update(capture=(t1 - t0) / 1e3, vision=(t2 - t1) / 1e3, plan=(t3 - t2) / 1e3)
        us["radio"] = (t4 - t3) / 1e3
        self._sim_events()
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
            vision=self._health(result),
            timings=self.timings.stats()
            if self.seq % 10 == 0 or self.latest is None
            else (self.latest.timings),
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
        t5 = time.perf_counter_ns()
        self.latest = tick
        if self.publisher is not None:
            self.publisher.publish(tick)
        t6 = time.perf_counter_ns()
        us.update(record=(t5 - t4) / 1e3, publish=(t6 - t5) / 1e3, total=(t6 - t0) / 1e3)
        self.timings.add(start_ns, us)
        self.seq += 1
        return tick

    def _capture(self) -> CapturedFrame | None:
        try:
            frame = self.source.read()
        except Exception as error:  # a driver fault is a missing frame, not the end
            return CapturedFrame(-1, self.clock.now_ns(), None, f"capture failed: {error}")
        if frame is not None and frame.image is not None:
            self.latest_image = frame.image
        if frame is None and not self._v.source_ended:
            self._v.source_ended = True
            self._event("source_ended", self.source.name)
        return frame

    def _see(self, frame: CapturedFrame, now_ns: int) -> VisionResult:
        if frame.image is None:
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
        v = self._v
        fresh = result.ok and result.status in (FrameStatus.TRACKED, FrameStatus.RESET)
        if not fresh:
            v.errors += 1
        if fresh:
            v.last_fresh_ns = now_ns
            if v.stale:
                v.fresh += 1
                if v.fresh >= self.fresh_to_resume:
                    v.stale, v.fresh = False, 0
                    self._event("vision_fresh", f"{self.fresh_to_resume} fresh frames")
        elif not v.stale and (
            v.last_fresh_ns is None or now_ns - v.last_fresh_ns > self.stale_after_ns
        ):
            v.stale, v.fresh = True, 0
            self._event("vision_stale", result.error or "no fresh frame")
        self._last_result = result
        return result

    def _plan(self, world: WorldState) -> tuple[Plan | None, Inspection | None]:
        try:
            if not self.coordination:
                return control_arm_plan(world), None
            inspect = self.publisher is not None and self.publisher.wants_fields()
            plan = self.planner.step(world, inspect=inspect)
            return plan, self.planner.last_fields
        except Exception as error:  # a planner fault halts the robots, not the console
            self._event("planner_error", f"{type(error).__name__}: {error}")
            return None, None

    def _send(self, plan: Plan | None, world: WorldState, now_ns: int) -> bool:
        v = self._v
        holding = self.sim is not None and self.sim.holding
        go = (
            self.state is RunState.RUNNING
            and not v.stale
            and not holding
            and plan is not None
            and not v.source_ended
        )
        if go and plan is not None:
            self.radio.send(plan, world)
            v.last_halt_ns = None
            return True
        if v.last_halt_ns is None or now_ns - v.last_halt_ns >= HALT_REPEAT_NS:
            self.radio.halt()
            v.last_halt_ns = now_ns
        return False

    def _blank_world(self) -> WorldState:
        return self.pipeline.tracker.world()

    def _health(self, result: VisionResult | None) -> VisionHealth:
        v = self._v
        if result is None:
            return VisionHealth("none", None, 0.0, 0, False, v.stale, v.fresh, v.errors, False)
        return VisionHealth(
            status=result.status.value,
            error=result.error,
            detect_us=result.detect_us,
            home_seen=sum(1 for age in result.home_ages_ns.values() if age == 0),
            ball_seen=result.world.ball is not None and result.world.ball.age_ns == 0,
            stale=v.stale,
            fresh_frames=v.fresh,
            frame_errors=v.errors,
            source_ended=v.source_ended,
        )

    def _sim_events(self) -> None:
        if self.sim is None:
            return
        events = self.sim.simulator.match.events
        for clock_s, event in events[self._v.events_seen :]:
            self._event(str(event.value), f"at {clock_s:.1f} s")
        self._v.events_seen = len(events)

    def sim_status(self) -> SimStatus | None:
        if self.sim is None:
            return None
        sim = self.sim.simulator
        match = sim.match
        return SimStatus(
            paused=sim.paused,
            speed=sim.speed,
            opponents=self.sim.opponents,
            failed=tuple(sorted(match.failed)),
            clock_s=match.referee.clock_s,
            goals_for=match.metrics.goals_for,
            goals_against=match.metrics.goals_against,
            holding=self.sim.holding,
            truth=self.sim.truth(),
            locked_robots=match.metrics.locked_robots,
        )

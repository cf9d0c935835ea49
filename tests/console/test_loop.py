"""The match loop end to end with a manual clock: simulator render -> real vision -> MAPS ->
radio v1 bytes -> the simulated robots' firmware; and what it does when parts fail."""

from __future__ import annotations

import math

import numpy as np
import pytest

from server.console.clock import ManualClock
from server.console.loop import MatchLoop
from server.console.sim_source import SimSource, sim_radio
from server.console.ticks import RunState, Tick
from server.maps.health import CONTACT_M
from server.radio.link import SerialLink
from server.vision.sources import CapturedFrame
from server.world import Command


class FlakySource(SimSource):
    """The simulator's camera, with frames replaced by ``faults[seq]`` (a stall, junk, an error)."""

    def __init__(self, faults: dict[int, object]) -> None:
        super().__init__()
        self.faults = faults

    def read(self) -> CapturedFrame:
        frame = super().read()
        fault = self.faults.get(frame.seq)
        if fault is None:
            return frame
        if isinstance(fault, str) and fault == "raise":
            raise OSError("camera unplugged")
        if isinstance(fault, str) and fault == "stall":
            return CapturedFrame(frame.seq, frame.t_ns, None, "camera: no frame (stalled)")
        return CapturedFrame(frame.seq, frame.t_ns, fault, None)  # type: ignore[arg-type]


def _loop(source: SimSource) -> tuple[MatchLoop, ManualClock]:
    clock = ManualClock(start_ns=1_000_000_000)
    return MatchLoop(
        source, source.calibration(), sim_radio(source), sim=source, clock=clock
    ), clock


def _run(loop: MatchLoop, clock: ManualClock, ticks: int) -> list[Tick]:
    out = []
    for _ in range(ticks):
        out.append(loop.tick())
        clock.advance(loop.period_ns)
    return out


def test_ten_simulated_seconds_robots_go_where_the_plan_says() -> None:
    sim = SimSource()
    loop, clock = _loop(sim)
    ticks = _run(loop, clock, 600)
    assert all(t.vision.error is None for t in ticks[1:])
    sent = [t for t in ticks if t.sent]
    assert len(sent) > 550  # only the first frames (and referee restarts) hold the robots
    # Every plan went over the air as v1 bytes and the robots' firmware decoded each one.
    counts = sim.simulator.match.decoder.counts()
    assert counts.crc_errors == 0 and counts.malformed == 0
    assert counts.frames_ok == ticks[-1].radio.frames_sent
    # Vision sees where the robots truly are (the real pipeline on rendered frames).
    last = ticks[-1]
    assert last.sim is not None
    for robot in last.world.home:
        true = next(r for r in last.sim.truth.home if r.id == robot.id)
        assert math.hypot(robot.x_m - true.x_m, robot.y_m - true.y_m) < 0.03
    # Robots move towards their commanded goto targets: over the next 0.5 s, the true
    # displacement points at the target in most cases where the target is not yet reached.
    # Windows with a restart's hold in them are left out: a kick-off puts the robots on their
    # spots by hand (the team scores about once a second against the blocks).
    lead = 30
    towards = total = 0
    moved: list[float] = []
    for i, tick in enumerate(ticks[:-lead]):
        if not all(t.sent for t in ticks[i : i + lead + 1]):
            continue
        if tick.plan is None or tick.sim is None or ticks[i + lead].sim is None:
            continue
        later = ticks[i + lead].sim
        assert later is not None
        for planned in tick.plan.robots:
            if planned.command is not Command.GOTO:
                continue
            now = next(r for r in tick.sim.truth.home if r.id == planned.id)
            then = next(r for r in later.truth.home if r.id == planned.id)
            others = [
                *(r for r in tick.sim.truth.home if r.id != now.id),
                *tick.sim.truth.opponents,
            ]
            if any(math.hypot(o.x_m - now.x_m, o.y_m - now.y_m) < CONTACT_M for o in others):
                continue  # wedged on a block or a team-mate: a lock, not a missed order
            to_target = np.array([planned.target_x_m - now.x_m, planned.target_y_m - now.y_m])
            distance = float(np.hypot(*to_target))
            if distance < 0.2:
                continue
            step = np.array([then.x_m - now.x_m, then.y_m - now.y_m])
            total += 1
            towards += int(step @ to_target / distance > 0.02)
            moved.append(float(np.hypot(*step)))
    assert total > 300
    assert towards / total > 0.75, (towards, total)
    assert np.mean(moved) > 0.08  # about 0.3 m/s or more on average


@pytest.mark.faults
def test_stale_vision_halts_until_five_fresh_frames() -> None:
    stall = dict.fromkeys(range(60, 90), "stall")  # half a second without frames
    sim = FlakySource(stall)
    loop, clock = _loop(sim)
    ticks = _run(loop, clock, 120)
    # Nothing moves during the referee's kick-off hold (0.5 s); then every plan goes out.
    held = [t for t in ticks[:60] if t.sim is not None and t.sim.holding]
    assert len(held) >= 20 and not any(t.sent for t in held)
    assert all(t.sent for t in ticks[len(held) : 60])
    # 250 ms is 15 frame periods: the loop keeps sending (coasting) until then, then halts.
    stale_from = next(i for i, t in enumerate(ticks) if i >= 60 and t.vision.stale)
    assert 60 + 14 <= stale_from <= 60 + 16
    assert not any(t.sent for t in ticks[stale_from:94])
    # Frames return at 90; the robots move again with the fifth fresh one.
    assert [t.sent for t in ticks[90:95]] == [False, False, False, False, True]
    kinds = [e.kind for t in ticks for e in t.events]
    assert kinds.count("vision_stale") == 1 and kinds.count("vision_fresh") == 2
    halts = ticks[-1].radio.halt_frames_sent
    assert halts >= 3  # on going stale, then every 100 ms while stale


@pytest.mark.parametrize(
    ("fault", "message"),
    [
        ("raise", "camera unplugged"),
        ("stall", "stalled"),
        (np.zeros((10, 10, 3), np.uint8), "calibration is for 780x580"),
        (np.zeros((580, 780), np.uint8), "BGR colour image"),
        ("not an image", "image array"),
    ],
)
@pytest.mark.faults
def test_a_bad_frame_is_reported_and_the_loop_goes_on(fault: object, message: str) -> None:
    sim = FlakySource({40: fault})
    loop, clock = _loop(sim)
    ticks = _run(loop, clock, 45)
    bad = ticks[40]
    assert bad.vision.error is not None and message in bad.vision.error
    assert ticks[41].vision.error is None and ticks[41].sent  # one bad frame: no halt
    assert ticks[-1].vision.frame_errors == 1


def test_requests_apply_on_the_next_tick() -> None:
    sim = SimSource()
    loop, clock = _loop(sim)
    _run(loop, clock, 10)
    future = loop.call(lambda: loop.update_params({"base_ramp_height": 80.0}, "test"))
    assert loop.params.base_ramp_height == 40.0 and not future.done()
    tick = loop.tick()
    assert future.done() and tick.params.base_ramp_height == 80.0
    loop.call(loop.pause)
    clock.advance(loop.period_ns)
    paused = _run(loop, clock, 5)
    assert all(t.state is RunState.PAUSED and not t.sent for t in paused)
    assert len({t.sim.clock_s for t in paused if t.sim is not None}) == 1
    failing = loop.call(lambda: loop.set_failure(42, True))
    loop.tick()
    with pytest.raises(ValueError, match="no robot 42"):
        failing.result()


@pytest.mark.faults
def test_a_lost_radio_does_not_stop_the_loop(tmp_path: object) -> None:
    sim = SimSource()
    radio = SerialLink("/dev/no-such-radio", min_backoff_s=0.01, max_backoff_s=0.05)
    clock = ManualClock()
    loop = MatchLoop(sim, sim.calibration(), radio, sim=sim, clock=clock)
    ticks = _run(loop, clock, 40)
    assert ticks[-1].sent and not ticks[-1].radio.link_up
    assert "no-such-radio" in (ticks[-1].radio.last_error or "")
    loop.stop()

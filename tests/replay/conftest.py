"""A real recording for the replay tests: ten simulated seconds through the match loop and its
recorder on a manual clock, with the operator's actions in it (a weight change, a pause, a
failure, a halt) and a goal, and the frames the loop published kept to compare with."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from server.console.app import create_app
from server.console.clock import ManualClock
from server.console.loop import MatchLoop
from server.console.settings import ConsoleSettings
from server.console.sim_source import SimSource, sim_radio
from server.console.ticks import Tick
from server.recording.library import Library
from server.recording.writer import Recorder
from tests.console.servers import TOKEN

TICKS = 600
GOAL_TICK = 500


@dataclass
class Published:
    ticks: list[Tick] = field(default_factory=list)

    def publish(self, tick: Tick) -> None:
        self.ticks.append(tick)

    def wanted_fields(self) -> bool:
        return True  # every working field, as a viewer of each would have them


@dataclass(frozen=True)
class Recorded:
    path: Path
    published: list[Tick] = field(repr=False)


@pytest.fixture(scope="session")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Recorded:
    folder = tmp_path_factory.mktemp("replay")
    recorder = Recorder(folder, metadata={"source": "sim"})
    source = SimSource()
    clock = ManualClock(start_ns=1_000_000_000)
    published = Published()
    loop = MatchLoop(
        source,
        source.calibration(),
        sim_radio(source),
        sim=source,
        clock=clock,
        recorder=recorder,
        publisher=published,
    )
    recorder.record_params(clock.now_ns(), loop.params, {}, "start")
    for i in range(TICKS):
        if i == 120:
            loop.call(lambda: loop.update_params({"base_ramp_height": 55.0}, "api"))
        if i == 200:
            loop.call(loop.pause)
        if i == 260:
            loop.call(loop.start)
        if i == 300:
            loop.call(lambda: loop.set_failure(2, True))
        if i == 420:
            loop.halt_now("operator")
        if i == 450:
            loop.call(loop.start)
        if i == GOAL_TICK:  # the ball sent into the opponent's goal: the referee scores it
            source.simulator.match.physics.teleport_ball(1.25, 0.0, 4.0, 0.0)
        loop.tick()
        clock.advance(loop.period_ns)
    return Recorded(recorder.close(), published.ticks)


@pytest.fixture
def review(recorded: Recorded) -> Iterator[TestClient]:
    settings = ConsoleSettings(token=TOKEN, viser_port=-1)
    app = create_app(settings, review=Library(recorded.path.parent))
    with TestClient(app, base_url="http://127.0.0.1") as client:
        yield client

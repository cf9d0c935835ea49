"""Health changes are events: a robot going dead or coming back, and the roles given anew, reach
the stream's events and the recording's ``/events`` (so a replay can jump to them)."""

from __future__ import annotations

from pathlib import Path

from server.console.clock import ManualClock
from server.console.loop import MatchLoop
from server.console.sim_source import SimSource, sim_radio
from server.maps.health import health_events
from server.recording.reader import RecordingReader
from server.recording.writer import Recorder
from server.world import Command, Mode, Plan, RobotHealth, RobotPlan, Role


def _plan(*robots: tuple[int, Role, RobotHealth]) -> Plan:
    return Plan(
        Mode.ATTACK,
        None,
        tuple(RobotPlan(i, role, Command.GOTO, 0.0, 0.0, health) for i, role, health in robots),
    )


OK, SUSPECT, FAILED = RobotHealth.OK, RobotHealth.SUSPECT, RobotHealth.FAILED


def test_going_bad_recovering_and_new_roles_are_events_and_suspect_alone_is_not() -> None:
    team = _plan((0, Role.GOALIE, OK), (1, Role.DEFENDER, OK), (2, Role.CENTRE, OK))
    doubt = _plan((0, Role.GOALIE, OK), (1, Role.DEFENDER, SUSPECT), (2, Role.CENTRE, OK))
    dead = _plan((0, Role.GOALIE, OK), (1, Role.DEFENDER, FAILED), (2, Role.DEFENDER, OK))
    back = _plan((0, Role.GOALIE, OK), (1, Role.DEFENDER, SUSPECT), (2, Role.CENTRE, OK))
    assert health_events(None, team) == []
    assert health_events(team, doubt) == []
    assert health_events(doubt, dead) == [
        ("health", "robot 1 (defender): failed"),
        ("reallocation", "robot 2 centre -> defender"),
    ]
    assert health_events(dead, dead) == []
    assert health_events(dead, back) == [
        ("recovered", "robot 1 (defender): failed -> suspect"),
        ("reallocation", "robot 2 defender -> centre"),
    ]


def test_a_robot_that_dies_and_comes_back_is_in_the_stream_and_the_recording(
    tmp_path: Path,
) -> None:
    recorder = Recorder(tmp_path, metadata={"source": "sim"})
    source = SimSource()
    clock = ManualClock(start_ns=1_000_000_000)
    loop = MatchLoop(
        source, source.calibration(), sim_radio(source), sim=source, clock=clock, recorder=recorder
    )
    streamed = []
    for i in range(720):
        if i == 60:  # the defender dies, free and away from where it is sent
            loop.call(lambda: loop.set_failure(1, True))
            source.simulator.teleport_robot(1, -0.6, 0.55)
        if i == 420:
            loop.call(lambda: loop.set_failure(1, False))
        streamed += [(e.kind, e.detail) for e in loop.tick().events]
        clock.advance(loop.period_ns)
    path = recorder.close()
    assert ("health", "robot 1 (defender): failed") in streamed
    assert any(kind == "reallocation" and "robot 1" not in d for kind, d in streamed)
    assert any(kind == "recovered" and d.startswith("robot 1 ") for kind, d in streamed)
    died = streamed.index(("health", "robot 1 (defender): failed"))
    assert streamed.index(next(e for e in streamed if e[0] == "recovered")) > died
    with RecordingReader(path) as reader:
        recorded = [(e.kind, e.detail) for e in reader.events()]
    for event in streamed:
        if event[0] in ("health", "recovered", "reallocation"):
            assert event in recorded

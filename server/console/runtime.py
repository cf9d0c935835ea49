"""Everything one ``serve`` process runs, built from its settings: source, radio, planner,
recorder, loop and the stream's broadcaster. Built in the app's lifespan, never at import."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from server import __version__
from server.console.loop import MatchLoop
from server.console.settings import SSLSIM, ConsoleSettings
from server.console.sim_source import SimSource, sim_radio
from server.console.sources import open_source, parse_source
from server.console.stream import Broadcaster
from server.errors import UserError
from server.league.net import VISION_GROUP, SimRobotLink, parse_endpoint
from server.league.out import SslOut
from server.league.source import LeagueSource
from server.league.view import LeagueView, TeamColour
from server.maps.planner import Planner, warm_up
from server.radio.interface import RadioLink
from server.radio.link import SerialLink
from server.recording.backlog import Backlog, TickTee
from server.recording.writer import Recorder
from server.snapshot import load_initial


@dataclass
class Console:
    settings: ConsoleSettings
    loop: MatchLoop
    hub: Broadcaster
    recorder: Recorder | None
    started_ns: int
    backlog: Backlog = field(default_factory=Backlog)
    """The last 30 s of ticks, for instant replay."""
    closed: bool = False

    @property
    def source_name(self) -> str:
        return self.loop.source.name

    def close(self) -> Path | None:
        """Halt the robots, stop the loop, finish the recording (in that order; idempotent)."""
        if self.closed:
            return None if self.recorder is None else self.recorder.close()
        self.closed = True
        self.loop.radio.halt()
        self.loop.stop()
        return None if self.recorder is None else self.recorder.close()


def build_console(settings: ConsoleSettings, hub: Broadcaster | None = None) -> Console:
    spec = parse_source(settings.source)
    source, calibration = open_source(
        spec,
        fps=settings.fps,
        calibration=settings.calibration,
        opponents=settings.opponents,
        seed=settings.seed,
        profile=settings.profile,
        team=settings.team,
        referee=settings.referee,
        interface=settings.ssl_interface,
    )
    world_out: SslOut | None = None
    try:
        sim = source if isinstance(source, SimSource) else None
        league = source if isinstance(source, LeagueSource) else None
        # With league vision our frame follows the referee's sides; otherwise it is the league's.
        colour = TeamColour(settings.team)
        view = (lambda: league.vision.view) if league is not None else (lambda: LeagueView(colour))
        radio: RadioLink
        if settings.radio == "sim":
            if sim is None:
                raise UserError(
                    "--radio sim drives the simulated robots: it needs --source sim "
                    "(a league simulator is --radio sslsim:HOST:PORT)"
                )
            radio = sim_radio(sim)
        elif settings.radio.startswith(SSLSIM):
            if league is None:
                raise UserError("--radio sslsim drives a league simulator: it needs --source ssl")
            endpoint = parse_endpoint(settings.radio.removeprefix(SSLSIM), "", "--radio")
            radio = SimRobotLink(endpoint, view)
        else:
            radio = SerialLink(settings.radio, baud=settings.baud)
        if settings.ssl_out is not None:
            out = parse_endpoint(settings.ssl_out, VISION_GROUP, "--ssl-out")
            world_out = SslOut(out, view, interface=settings.ssl_interface)
        initial = None if settings.initial is None else load_initial(settings.initial)
    except BaseException:
        source.close()
        if world_out is not None:
            world_out.close()
        raise
    hub = Broadcaster() if hub is None else hub
    backlog = Backlog()
    recorder = None
    if settings.record is not None:
        # A folder that cannot be written raises the recorder's alarm; the match still starts.
        recorder = Recorder(
            settings.record,
            metadata={"source": str(spec), "radio": settings.radio, "version": __version__},
        )
    warm_up()  # the first tick must not wait for numba to compile the planner
    loop = MatchLoop(
        source,
        calibration,
        radio,
        sim=sim,
        league=league,
        world_out=world_out,
        planner=Planner(),
        publisher=hub,
        recorder=TickTee(backlog, recorder),
        initial=initial,
        fps=settings.fps,
        stale_after_ms=settings.stale_after_ms,
        fresh_to_resume=settings.fresh_frames_to_resume,
    )
    if recorder is not None:
        recorder.record_params(time.monotonic_ns(), loop.params, {}, "start")
    return Console(settings, loop, hub, recorder, time.monotonic_ns(), backlog)

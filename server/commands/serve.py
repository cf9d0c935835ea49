"""``maps-console serve``: the live console, the loop and its API (DESIGN.md §3, §4).

Everything is checked and opened before the server starts, so bad input ends with one clear
line; the dashboard link with the token is printed once the port is bound. SIGTERM halts the
robots at once (before uvicorn's graceful shutdown), closes the stream's clients with 1012 and
finishes the recording; then the process ends without the interpreter's teardown, so the
"stopped in" figure it prints is the whole shutdown.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import errno
import logging
import os
import signal
import socket
import sys
import threading
import time
from pathlib import Path
from types import FrameType
from typing import NoReturn

import uvicorn
from fastapi import FastAPI

from server.console.app import create_app
from server.console.runtime import Console, build_console
from server.console.settings import ConsoleSettings, load_settings
from server.errors import UserError
from server.sim.opponents import LAYOUTS
from server.sim.profile import PROFILE_NAMES

SEND_BUFFER_BYTES = 32 * 1024
WS_MAX_MESSAGE_BYTES = 64 * 1024
GRACEFUL_S = 0.25
"""How long open connections get to close at shutdown (a client that never reads is cut)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--host", default=None, help="address to bind (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=None, help="port (default 8000; 0: any)")
    parser.add_argument(
        "--source",
        default=None,
        help="sim (default), camera:N, video:PATH, frames:DIR or ssl:[GROUP:]PORT (league vision)",
    )
    parser.add_argument(
        "--radio",
        default=None,
        help="sim (default), a serial device / URL, or sslsim:HOST:PORT (a league simulator)",
    )
    parser.add_argument("--baud", type=int, default=None, help="serial baud rate (115200)")
    record = parser.add_mutually_exclusive_group()
    record.add_argument("--record", default=None, metavar="DIR", help="recordings folder")
    record.add_argument("--no-record", action="store_true", help="do not record the match")
    parser.add_argument("--token", default=None, help="the token for changes (default: random)")
    parser.add_argument("--fps", type=float, default=None, help="camera rate (default 60)")
    parser.add_argument(
        "--calibration", default=None, metavar="FILE.json", help="camera calibration"
    )
    parser.add_argument("--initial", default=None, metavar="FILE.json", help="start world for ids")
    parser.add_argument("--opponents", default=None, choices=LAYOUTS, help="simulated opposition")
    parser.add_argument("--seed", type=int, default=None, help="simulator seed")
    parser.add_argument(
        "--profile", default=None, choices=PROFILE_NAMES, help="simulated robots (modern)"
    )
    parser.add_argument(
        "--presets", default=None, metavar="DIR", help="parameter presets folder (presets)"
    )
    parser.add_argument(
        "--calibrations",
        default=None,
        metavar="DIR",
        help="folder the calibration page saves to (calibrations)",
    )
    parser.add_argument(
        "--team", default=None, choices=("yellow", "blue"), help="our colour (league; yellow)"
    )
    parser.add_argument(
        "--referee", default=None, metavar="[GROUP:]PORT", help="the game controller (league)"
    )
    parser.add_argument(
        "--ssl-out", default=None, metavar="[GROUP:]PORT", help="send our vision as league packets"
    )
    parser.add_argument(
        "--ssl-interface",
        default=None,
        metavar="IP",
        help="the interface league multicast is joined on and sent from (default: any)",
    )
    parser.add_argument(
        "--viser-port",
        type=int,
        default=None,
        metavar="N",
        help="port of the 3D view on 127.0.0.1 (default 8080; 0: any free; -1: none)",
    )


class _Server(uvicorn.Server):
    """uvicorn's server, halting the robots the moment a stop signal arrives, and starting its
    shutdown at once (uvicorn itself looks for a stop request every 100 ms)."""

    def __init__(self, config: uvicorn.Config, console: Console) -> None:
        super().__init__(config)
        self.console = console
        self.exit_ns: int | None = None
        self._wake: asyncio.Event | None = None
        self._loop: asyncio.AbstractEventLoop | None = None

    def handle_exit(self, sig: int, frame: FrameType | None) -> None:
        if self.exit_ns is None:
            self.exit_ns = time.monotonic_ns()
            # A thread: the signal may interrupt code holding the radio's lock.
            threading.Thread(
                target=self.console.loop.halt_now, args=("shutdown",), daemon=True
            ).start()
        super().handle_exit(sig, frame)
        if self._loop is not None and self._wake is not None:
            self._loop.call_soon_threadsafe(self._wake.set)

    async def main_loop(self) -> None:
        self._loop, self._wake = asyncio.get_running_loop(), asyncio.Event()
        counter = 0
        while not await self.on_tick(counter):  # on_tick keeps uvicorn's own housekeeping
            counter = (counter + 1) % 864_000
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self._wake.wait(), 0.1)


def server_config(app: FastAPI) -> uvicorn.Config:
    return uvicorn.Config(
        app,
        log_level="warning",
        # uvicorn hands this to asyncio.timeout, which takes seconds as a float.
        timeout_graceful_shutdown=GRACEFUL_S,  # type: ignore[arg-type]
        lifespan="on",
        # A client's messages are small subscriptions; a bigger one closes its socket (1009).
        ws_max_size=WS_MAX_MESSAGE_BYTES,
    )


def bind(settings: ConsoleSettings) -> socket.socket:
    family = socket.AF_INET6 if ":" in settings.host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    # Accepted sockets inherit this: a small kernel send buffer makes a slow viewer's sends back
    # up within about a second, so latest-wins drops its frames instead of the kernel queueing
    # seconds of stale ones (autotuning would let it grow to megabytes per client).
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, SEND_BUFFER_BYTES)
    try:
        sock.bind((settings.host, settings.port))
    except OSError as error:
        sock.close()
        if error.errno == errno.EADDRINUSE:
            raise UserError(
                f"port {settings.port} on {settings.host} is taken (another console?): pick "
                f'another with --port N (make run ARGS="--port N")'
            ) from None
        raise UserError(
            f"cannot listen on {settings.host}:{settings.port}: {error.strerror}"
        ) from None
    sock.listen(128)
    sock.set_inheritable(True)
    return sock


def _say(text: str) -> None:
    """Progress on stdout, before the link: stderr is kept for the one line of an error."""
    line = text if text.startswith(" ") else f"maps-console: {text}"
    print(line, flush=True)


def run(args: argparse.Namespace) -> int:
    settings = load_settings(
        host=args.host,
        port=args.port,
        source=args.source,
        radio=args.radio,
        baud=args.baud,
        record=None if args.record is None else Path(args.record),
        token=args.token,
        fps=args.fps,
        calibration=None if args.calibration is None else Path(args.calibration),
        initial=None if args.initial is None else Path(args.initial),
        opponents=args.opponents,
        seed=args.seed,
        profile=args.profile,
        presets=None if args.presets is None else Path(args.presets),
        calibrations=None if args.calibrations is None else Path(args.calibrations),
        viser_port=args.viser_port,
        team=args.team,
        referee=args.referee,
        ssl_out=args.ssl_out,
        ssl_interface=args.ssl_interface,
    )
    if args.no_record:
        settings = settings.model_copy(update={"record": None})
    settings = settings.with_token()
    sock = bind(settings)
    started_ns = time.monotonic_ns()
    # Start-up takes seconds (numba loads or compiles the planner's kernels): say what is going on.
    where = f"{settings.host}:{sock.getsockname()[1]}"
    _say(f"starting on {where} (source {settings.source}, radio {settings.radio})")
    _say("  opening the devices and loading the planner's kernels (numba compiles them once)...")
    try:
        console = build_console(settings)
    except BaseException:
        sock.close()
        raise
    _say(f"  ready in {(time.monotonic_ns() - started_ns) / 1e9:.1f} s; starting the web server")
    app = create_app(settings, build=lambda _: console)
    config = server_config(app)
    server = _Server(config, console)
    port = sock.getsockname()[1]
    recorder = console.recorder
    recording = "off" if recorder is None else str(recorder.path)
    if recorder is not None and recorder.alarm is not None:
        recording = f"FAILED ({recorder.alarm}); the match goes on"
    print(f"MAPS Console: {settings.dashboard_url(port)}", flush=True)
    print(
        f"  source {console.source_name}, radio {settings.radio}, recording {recording}", flush=True
    )
    # After a clean shutdown uvicorn re-raises the signal it caught; end normally instead.
    previous = signal.signal(signal.SIGTERM, lambda *_: None)
    try:
        server.run(sockets=[sock])
    finally:
        signal.signal(signal.SIGTERM, previous)
        sock.close()
        console.close()  # idempotent: the lifespan normally did it already
    if server.exit_ns is not None:  # stopped by a signal: the whole teardown is in the figure
        took_ms = (time.monotonic_ns() - server.exit_ns) / 1e6
        print(f"maps-console: stopped in {took_ms:.0f} ms (robots halted)", file=sys.stderr)
        _end_process()
    return 0


def _end_process() -> NoReturn:
    """End a process stopped by a signal without the interpreter's own teardown.

    Everything is done by now: the robots are halted, the clients closed, the recording finished
    and its file closed. What is left is freeing numba's compiled kernels, OpenCV and viser,
    which takes over a second on a busy machine (docs/reliability.md): nothing a user needs.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    logging.shutdown()
    os._exit(0)

"""A real console for the benchmarks that need one running: the simulator, no recording and no
3D view (viser would print its banner into the JSON on stdout), served by uvicorn in a thread."""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

import uvicorn

from server.console.app import create_app
from server.console.loop import MatchLoop
from server.console.settings import ConsoleSettings

TOKEN = "bench-token-0123"


@contextmanager
def live_console() -> Iterator[tuple[int, MatchLoop]]:
    """(port, loop) of a console on an ephemeral port of 127.0.0.1, warmed up for a second."""
    app = create_app(ConsoleSettings(token=TOKEN, record=None, viser_port=-1))
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", lifespan="on"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]})
    thread.start()
    try:
        while not server.started:
            time.sleep(0.02)
        time.sleep(1.0)  # warm up: JIT, first frames
        yield sock.getsockname()[1], app.state.console.loop
    finally:
        server.should_exit = True
        thread.join(10)
        sock.close()


def loop_hz(loop: MatchLoop, seconds: float) -> float:
    """The loop's ticks per second over the next ``seconds``."""
    start_seq, start = loop.seq, time.monotonic()
    time.sleep(seconds)
    return float((loop.seq - start_seq) / (time.monotonic() - start))

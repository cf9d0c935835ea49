"""How long ``serve`` takes to end after SIGTERM: signal to process exit, and what it prints.

Each run starts a real ``maps-console serve`` (simulator, recording on, the 3D view on, one
WebSocket viewer), lets it run two seconds, sends SIGTERM and waits for the process to exit. The
baseline, measured in the same run the same way: a bare uvicorn serving an empty FastAPI app
(uvicorn's own shutdown, the floor). ``stopped_ms`` is the "stopped in ..." figure the process
printed, which should cover the whole teardown (it is the gap to the exit that matters).
"""

from __future__ import annotations

import re
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from websockets.sync.client import connect

from server.benchmarks.harness import Case

TARGET_MS = 500.0
_BARE = """
import socket, sys, uvicorn
from fastapi import FastAPI
sock = socket.socket(); sock.bind(("127.0.0.1", 0)); sock.listen(8)
print(f"http://127.0.0.1:{sock.getsockname()[1]}/?token=x", flush=True)
uvicorn.Server(uvicorn.Config(FastAPI(), log_level="warning")).run(sockets=[sock])
"""
_LINK = re.compile(r"http://127\.0\.0\.1:(\d+)/")
_STOPPED = re.compile(r"stopped in (\d+) ms")


def _viewer(port: int, stop: threading.Event) -> None:
    try:
        with connect(f"ws://127.0.0.1:{port}/ws/live", open_timeout=10) as ws:
            while not stop.is_set():
                ws.recv(timeout=5)
    except Exception:  # the server closing it (1012) is the end we expect
        return


def _one(command: list[str], viewer: bool) -> tuple[float, float | None]:
    """Milliseconds from SIGTERM to exit, and the "stopped in" figure printed (if any)."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert process.stdout is not None
    line = process.stdout.readline()
    while line and not _LINK.search(line):  # serve's start-up progress comes before its link
        line = process.stdout.readline()
    match = _LINK.search(line)
    if match is None:
        process.kill()
        raise RuntimeError(f"did not start: {process.communicate()[1][-500:]}")
    stop = threading.Event()
    watcher = threading.Thread(target=_viewer, args=(int(match[1]), stop), daemon=True)
    if viewer:
        watcher.start()
    time.sleep(2.0)
    start = time.perf_counter()
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=30)
    took_ms = (time.perf_counter() - start) * 1e3
    stop.set()
    stopped = _STOPPED.search(err)
    return took_ms, None if stopped is None else float(stopped[1])


def cases(quick: bool) -> list[Case]:
    runs = 2 if quick else 7
    folder = Path(tempfile.mkdtemp(prefix="shutdown-bench-"))
    serve = [sys.executable, "-m", "server", "serve", "--port", "0", "--viser-port", "0"]
    serve += ["--record", str(folder)]
    bare = [sys.executable, "-c", _BARE]
    exits, printed, baseline = [], [], []
    for _ in range(runs):  # interleaved, so both see the same neighbours
        took_ms, stopped_ms = _one(serve, viewer=True)
        exits.append(took_ms)
        if stopped_ms is not None:
            printed.append(stopped_ms)
        baseline.append(_one(bare, viewer=False)[0])
    median_exit_ms = statistics.median(exits)
    return [
        Case(
            "serve: SIGTERM to process exit (sim, recording, 3D view, 1 viewer)",
            median_exit_ms * 1e3,
            "bare uvicorn, empty app: SIGTERM to exit",
            statistics.median(baseline) * 1e3,
            target_us=TARGET_MS * 1e3,
            extra={
                "runs": runs,
                "exit_ms": [round(x) for x in exits],
                "printed_stopped_ms": [round(x) for x in printed],
                "unreported_ms": round(median_exit_ms - statistics.median(printed or [0.0])),
            },
        )
    ]

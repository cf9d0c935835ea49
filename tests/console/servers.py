"""Real servers for the console's tests: uvicorn in a thread, or ``maps-console serve`` as a
process, each on an ephemeral port of 127.0.0.1."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import uvicorn
from fastapi import FastAPI

TOKEN = "test-token-0123456789"
URL_LINE = re.compile(r"http://127\.0\.0\.1:(\d+)/\?token=(\S+)")


class ServerThread:
    """uvicorn serving ``app`` in a thread (its lifespan runs, so the loop does too)."""

    def __init__(self, app: FastAPI) -> None:
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        config = uvicorn.Config(app, log_level="warning", lifespan="on")
        self.server = uvicorn.Server(config)
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [self.sock]})

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def __enter__(self) -> ServerThread:
        self.thread.start()
        deadline = time.monotonic() + 30
        while not self.server.started:
            if time.monotonic() > deadline or not self.thread.is_alive():
                raise RuntimeError("uvicorn did not start")
            time.sleep(0.02)
        return self

    def __exit__(self, *exc: object) -> None:
        self.server.should_exit = True
        self.thread.join(10)
        self.sock.close()


class ServeProcess:
    """``maps-console serve --port 0`` as a child process; the port is read from its link."""

    def __init__(self, *args: str, env: dict[str, str] | None = None) -> None:
        command = [sys.executable, "-m", "server", "serve", "--port", "0", *args]
        self.process = subprocess.Popen(
            command,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, **(env or {})},
            cwd=Path(__file__).resolve().parents[2],
        )
        self.port = 0
        self.token = ""
        self.first_line = ""
        self.said: list[str] = []

    def __enter__(self) -> ServeProcess:
        assert self.process.stdout is not None
        # The start-up's progress lines come first, then the link.
        line = self.process.stdout.readline()
        while line and not line.startswith("MAPS Console:"):
            self.said.append(line.rstrip("\n"))
            line = self.process.stdout.readline()
        match = URL_LINE.search(line)
        if match is None:
            self.process.kill()
            _, err = self.process.communicate(timeout=10)
            raise RuntimeError(f"serve did not print its link: {line!r} {err[-2000:]}")
        self.first_line = line
        self.port, self.token = int(match[1]), match[2]
        return self

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def rss_bytes(self) -> int:
        status = Path(f"/proc/{self.process.pid}/status").read_text()
        kib = next(int(line.split()[1]) for line in status.splitlines() if line.startswith("VmRSS"))
        return kib * 1024

    def terminate(self, timeout_s: float = 10.0) -> tuple[int, str, str]:
        self.process.send_signal(signal.SIGTERM)
        out, err = self.process.communicate(timeout=timeout_s)
        return self.process.returncode, out, err

    def __exit__(self, *exc: object) -> None:
        if self.process.poll() is None:
            self.process.kill()
        self.process.communicate(timeout=10)  # also closes the pipes

"""``serve``'s folder and 3D-view flags reach the settings: a bad value is one clear line."""

from __future__ import annotations

import re
import subprocess
import sys

from tests.console.servers import ServeProcess


def serve(*flags: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "server", "serve", "--port", "0", *flags],
        check=False,
        capture_output=True,
        text=True,
        timeout=60,
    )


def test_a_bad_viser_port_is_named_in_one_line() -> None:
    done = serve("--viser-port", "70000", "--presets", "p", "--calibrations", "c")
    assert done.returncode != 0
    assert "viser_port" in done.stderr and "65535" in done.stderr
    assert "Traceback" not in done.stderr


def test_serve_says_what_it_does_while_it_starts_and_names_the_flag_for_a_taken_port() -> None:
    with ServeProcess("--no-record", "--viser-port", "-1") as server:
        # A second console on the same port: one line naming the flag, exit 2.
        again = subprocess.run(
            [sys.executable, "-m", "server", "serve", "--port", str(server.port), "--no-record"],
            check=False,
            capture_output=True,
            text=True,
            timeout=60,
        )
        said = server.said
        code, _, _ = server.terminate()
    assert again.returncode == 2
    lines = again.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in again.stderr
    assert f"port {server.port}" in lines[0] and "--port N" in lines[0]
    assert 'make run ARGS="--port N"' in lines[0]
    # Before its link it said where it starts, what it waits for, and when it was ready.
    assert any(f"starting on 127.0.0.1:{server.port}" in line for line in said)
    assert any("planner's kernels" in line for line in said)
    assert any(re.search(r"ready in \d+\.\d s", line) for line in said)
    assert code == 0

"""``serve``'s folder and 3D-view flags reach the settings: a bad value is one clear line."""

from __future__ import annotations

import subprocess
import sys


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

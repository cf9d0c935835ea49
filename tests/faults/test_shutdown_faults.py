"""SIGTERM on a real ``serve`` process: the "stopped in" figure it prints is the whole teardown,
and a radio receiver that stopped reading shows on health and does not hold up the shutdown."""

from __future__ import annotations

import re
import time
from pathlib import Path

import httpx
import pytest

from tests.console.servers import ServeProcess
from tests.faults.battery import FaultRecorder, count
from tests.radio.ptys import PtyEnd

pytestmark = [pytest.mark.slow, pytest.mark.faults]
STOPPED = re.compile(r"stopped in (\d+) ms")
UNREPORTED_MS = 250
"""How much of SIGTERM-to-exit the printed figure may leave out: signal delivery and the
kernel ending the process (a figure that left out the teardown missed it by over a second)."""


def test_the_stopped_in_figure_covers_the_whole_teardown(
    tmp_path: Path, faults: FaultRecorder
) -> None:
    """SIGTERM with a recording and the 3D view: the printed figure is the exit, near enough."""
    runs = count(1, 5)
    gaps = []
    for _ in range(runs):
        with ServeProcess("--record", str(tmp_path), "--viser-port", "0") as server:
            assert httpx.get(f"{server.base_url}/api/health", timeout=10).status_code == 200
            time.sleep(1.0)
            start = time.monotonic()
            code, _, err = server.terminate()
            exit_ms = (time.monotonic() - start) * 1e3
        assert code == 0, err
        printed = STOPPED.search(err)
        assert printed is not None, err
        assert "Traceback" not in err
        gaps.append(exit_ms - int(printed[1]))
    assert max(gaps) < UNREPORTED_MS, gaps
    faults.row(
        "SIGTERM: printed 'stopped in' vs the real exit",
        runs,
        f"at most {max(gaps):.0f} ms unreported",
        f"< {UNREPORTED_MS} ms",
    )


def test_a_stuck_radio_receiver_shows_on_health_and_shutdown_is_not_held_up(
    faults: FaultRecorder,
) -> None:
    """A radio receiver that stops reading: health degraded with the reason; SIGTERM still ends
    the process within half a second by its own figure."""
    radio = PtyEnd(reading=False)
    try:
        with ServeProcess("--radio", radio.slave_path, "--no-record", "--viser-port", "-1") as srv:
            deadline = time.monotonic() + 20
            health = {}
            while time.monotonic() < deadline:
                health = httpx.get(f"{srv.base_url}/api/health", timeout=10).json()
                # Vision may be the first reason at start-up: wait for the radio's own.
                if any("not taking bytes" in reason for reason in health.get("reasons", [])):
                    break
                time.sleep(0.2)
            code, _, err = srv.terminate()
    finally:
        radio.close()
    assert health["status"] == "degraded", health
    assert not health["radio_link_up"]
    assert any("not taking bytes" in reason for reason in health["reasons"]), health
    assert code == 0, err
    printed = STOPPED.search(err)
    assert printed is not None and int(printed[1]) <= 500, err
    faults.row(
        "serve with a radio receiver that never reads", 1, f"nothing (stopped in {printed[1]} ms)"
    )

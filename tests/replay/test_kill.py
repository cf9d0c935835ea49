"""A console killed with SIGKILL at a random moment: its recording recovers, opens for replay,
and loses at most about a second (DESIGN.md §7). ``MAPS_FAULTS=full`` (the fault battery) kills
30 times, ``make test`` 3; ``MAPS_FAULT_KILLS`` sets any count."""

from __future__ import annotations

import os
import random
import signal
import time
from pathlib import Path

import pytest

from server.recording.catalogue import info, recover
from server.recording.reader import RecordingReader
from tests.console.servers import ServeProcess

FULL = os.environ.get("MAPS_FAULTS", "") == "full"
KILLS = int(os.environ.get("MAPS_FAULT_KILLS", "30" if FULL else "3"))
LOST_AT_MOST_NS = 1_000_000_000


@pytest.mark.slow
@pytest.mark.faults
@pytest.mark.parametrize("attempt", range(KILLS))
def test_a_killed_console_s_recording_recovers_whole_to_its_last_second(
    tmp_path: Path, attempt: int
) -> None:
    rng = random.Random(attempt)
    folder = tmp_path / "recordings"
    with ServeProcess("--record", str(folder), "--viser-port", "-1") as serve:
        time.sleep(rng.uniform(1.0, 4.0))  # a random moment of the match
        killed_ns = time.monotonic_ns()  # the console's log times are this same clock
        serve.process.send_signal(signal.SIGKILL)
        serve.process.wait(10)
    parts = list(folder.glob("*.mcap.part"))
    assert len(parts) == 1
    assert info(parts[0]).status == "unfinished"
    recovered = recover(parts[0])
    assert recovered.status == "recovered"
    assert recovered.end_ns is not None
    assert killed_ns - recovered.end_ns <= LOST_AT_MOST_NS
    with RecordingReader(recovered.path) as reader:  # opens by its index, for replay
        last = reader.tick_at(reader.end_ns)
        assert last is not None
        assert killed_ns - last.t_ns <= LOST_AT_MOST_NS
        assert reader.tick_at(reader.start_ns) is not None

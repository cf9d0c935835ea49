"""The disk is allowed to fail (issue 11, item 4): a read-only or invalid folder at start-up, a
folder removed under the recorder, a full disk mid-match and a failing close each raise an alarm
(health, the tick's events, the recording's events kept in memory) and the match goes on."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path
from typing import IO

import httpx
import pytest

from server.console.clock import ManualClock
from server.console.loop import MatchLoop
from server.console.sim_source import SimSource, sim_radio
from server.recording.writer import ALARM, FLUSH_EVERY_S, Recorder
from tests.console.servers import ServeProcess


@contextlib.contextmanager
def read_only(folder: Path) -> Iterator[Path]:
    """``folder`` made read-only: by its mode, and (as root ignores modes) immutable too."""
    folder.mkdir(parents=True, exist_ok=True)
    folder.chmod(0o555)
    immutable = os.geteuid() == 0 and shutil.which("chattr") is not None
    if immutable:
        subprocess.run(["chattr", "+i", str(folder)], check=True)
    try:
        with pytest.raises(PermissionError):
            (folder / "probe").open("xb")  # the folder really is read-only
        yield folder
    finally:
        if immutable:
            subprocess.run(["chattr", "-i", str(folder)], check=True)
        folder.chmod(0o755)


class _FileKept:
    """An opener that keeps the recorder's real file object, to make its disk fill up later."""

    def __init__(self) -> None:
        self.file: IO[bytes] | None = None

    def __call__(self, path: Path) -> IO[bytes]:
        self.file = path.open("xb")
        return self.file

    def fill_disk(self) -> None:
        """From now on the file's descriptor is /dev/full: every write fails with ENOSPC."""
        assert self.file is not None
        full = os.open("/dev/full", os.O_WRONLY)
        os.dup2(full, self.file.fileno())
        os.close(full)


def _loop(recorder: Recorder) -> tuple[MatchLoop, ManualClock]:
    source = SimSource()
    clock = ManualClock(start_ns=1_000_000_000)
    loop = MatchLoop(
        source, source.calibration(), sim_radio(source), sim=source, clock=clock, recorder=recorder
    )
    return loop, clock


def _run(loop: MatchLoop, clock: ManualClock, ticks: int) -> list[str]:
    """Tick; the kinds of every event the ticks carried."""
    kinds = []
    for _ in range(ticks):
        tick = loop.tick()  # never raises: the match goes on
        kinds.extend(e.kind for e in tick.events)
        clock.advance(loop.period_ns)
    return kinds


def _until_alarm(recorder: Recorder, loop: MatchLoop, clock: ManualClock) -> list[str]:
    kinds: list[str] = []
    deadline = time.monotonic() + 10 * FLUSH_EVERY_S
    while ALARM not in kinds and time.monotonic() < deadline:
        kinds += _run(loop, clock, 5)
        time.sleep(0.05)
    return kinds


def test_a_read_only_folder_at_start_up_raises_the_alarm_and_the_match_starts(
    tmp_path: Path,
) -> None:
    with read_only(tmp_path / "ro") as folder:
        recorder = Recorder(folder)
        loop, clock = _loop(recorder)
        kinds = _run(loop, clock, 30)
        assert loop.seq == 30
        assert ALARM in kinds
        health = recorder.health()
        assert health.status == "failed"
        assert health.alarm is not None
        assert "cannot record in" in health.alarm
        assert any(e.kind == ALARM for e in recorder.events)
        recorder.close()  # no exception
        assert list(folder.iterdir()) == []


def test_a_folder_removed_under_the_recorder_raises_the_alarm(tmp_path: Path) -> None:
    folder = tmp_path / "gone"
    recorder = Recorder(folder)
    loop, clock = _loop(recorder)
    _run(loop, clock, 30)
    shutil.rmtree(folder)
    kinds = _until_alarm(recorder, loop, clock)
    assert ALARM in kinds
    assert recorder.alarm is not None
    assert "removed" in recorder.alarm
    seq = loop.seq
    _run(loop, clock, 10)
    assert loop.seq == seq + 10
    recorder.close()


def test_a_full_disk_mid_match_raises_the_alarm_and_a_failing_close_does_not_raise(
    tmp_path: Path,
) -> None:
    opener = _FileKept()
    recorder = Recorder(tmp_path, opener=opener)
    loop, clock = _loop(recorder)
    _run(loop, clock, 30)
    opener.fill_disk()
    kinds = _until_alarm(recorder, loop, clock)
    assert ALARM in kinds
    assert recorder.alarm is not None
    assert "disk is full" in recorder.alarm
    assert recorder.health().status == "failed"
    assert [e for e in recorder.events if e.kind == ALARM]
    path = recorder.close()  # the close fails on the full disk too: no exception
    assert path.name.endswith(".part")  # left as it was, to be recovered


def test_a_close_that_fails_raises_the_alarm_and_keeps_the_part_file(tmp_path: Path) -> None:
    opener = _FileKept()
    recorder = Recorder(tmp_path, opener=opener)
    loop, clock = _loop(recorder)
    _run(loop, clock, 20)
    opener.fill_disk()
    path = recorder.close()
    assert recorder.alarm is not None
    assert recorder.alarm.startswith(("could not finish", "recording stopped"))
    assert path.name.endswith(".part")


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["read-only", "not a folder"])
def test_serve_starts_with_the_alarm_raised_and_stops_without_a_traceback(
    tmp_path: Path, kind: str
) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    context = read_only(tmp_path / "ro") if kind == "read-only" else contextlib.nullcontext()
    with context as ro:
        folder = ro if ro is not None else blocker / "recordings"
        with ServeProcess("--record", str(folder), "--viser-port", "-1") as serve:
            base = f"http://127.0.0.1:{serve.port}"
            deadline = time.monotonic() + 30
            health = httpx.get(f"{base}/api/health").json()
            while health["ticks"] < 10 and time.monotonic() < deadline:
                time.sleep(0.2)
                health = httpx.get(f"{base}/api/health").json()
            assert health["loop_alive"]
            assert health["ticks"] >= 10  # the match goes on
            assert health["status"] == "degraded"
            assert health["alarms"]
            assert "cannot record in" in health["alarms"][0]
            assert health["recorder"]["status"] == "failed"
            state = httpx.get(f"{base}/api/state").json()
            assert "recorder_alarm" in [e["kind"] for e in state["events"]]
            name = health["recorder"]["path"]
            events = httpx.get(f"{base}/api/recordings/{name}/events").json()["events"]
            assert "recorder_alarm" in [e["kind"] for e in events]  # kept in memory
            code, _, err = serve.terminate(timeout_s=20)
            assert code == 0
            assert "Traceback" not in err

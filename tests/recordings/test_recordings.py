"""``maps-console recordings``: real recordings from the console's recorder, and what a crash
leaves of one (a ``.part`` cut mid-chunk), listed, summarised and recovered."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from mcap.reader import make_reader

from server.console.clock import ManualClock
from server.console.loop import MatchLoop
from server.console.sim_source import SimSource, sim_radio
from server.recording.catalogue import RecordingError, info, list_recordings, recover
from server.recording.writer import Recorder

TICKS = 240


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real match recording: four simulated seconds through the loop and its recorder."""
    folder = tmp_path_factory.mktemp("recordings")
    recorder = Recorder(folder, metadata={"source": "sim"})
    source = SimSource()
    clock = ManualClock(start_ns=1_000_000_000)
    loop = MatchLoop(source, source.calibration(), sim_radio(source), sim=source, clock=clock, recorder=recorder)
    for _ in range(TICKS):
        loop.tick()
        clock.advance(loop.period_ns)
    return recorder.close()


def _cut(path: Path, fraction: float, folder: Path) -> Path:
    """What a kill leaves: the first part of the file, no summary, named ``.mcap.part``."""
    data = path.read_bytes()
    part = folder / (path.name + ".part")
    part.write_bytes(data[: int(len(data) * fraction)])
    return part


def test_a_finished_recording_is_summarised_from_its_index(finished: Path) -> None:
    rec = info(finished)
    assert rec.finished
    assert rec.problem is None
    assert rec.topics["/world"] == rec.topics["/plan"] == TICKS
    assert {"/world", "/plan", "/radio/tx"} <= set(rec.topics)
    assert rec.messages == sum(rec.topics.values())
    assert 3.5 < rec.duration_s < 4.5  # 240 ticks at 60 Hz of the loop's own clock
    assert rec.metadata["match"]["source"] == "sim"


@pytest.mark.faults
def test_a_cut_recording_is_read_up_to_the_cut_and_recovered_whole(
    finished: Path, tmp_path: Path
) -> None:
    part = _cut(finished, 0.6, tmp_path)
    before = part.read_bytes()
    seen = info(part)
    assert not seen.finished
    assert seen.problem is not None and "cut" in seen.problem
    assert 0 < seen.messages < info(finished).messages
    rec = recover(part)
    assert rec.path == tmp_path / finished.name
    assert part.read_bytes() == before  # the .part is kept untouched: nothing is lost
    # The recovered file is a complete MCAP: any reader opens it through its summary.
    with rec.path.open("rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count == seen.messages
        worlds = [json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/world"])]
    assert len(worlds) == seen.topics["/world"]
    assert [w["seq"] for w in worlds] == sorted(w["seq"] for w in worlds)
    with pytest.raises(RecordingError, match="already exists"):
        recover(part)


def test_listing_reports_every_file_and_names_the_unreadable(
    finished: Path, tmp_path: Path
) -> None:
    (tmp_path / finished.name).write_bytes(finished.read_bytes())
    _cut(finished, 0.3, tmp_path)
    (tmp_path / "junk.mcap").write_bytes(b"not a recording at all")
    found = {rec.path.name: rec for rec in list_recordings(tmp_path)}
    assert found[finished.name].finished
    assert not found[finished.name + ".part"].finished
    assert found["junk.mcap"].problem is not None and "not an MCAP" in found["junk.mcap"].problem


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "server", "recordings", *args],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def test_the_cli_lists_and_recovers_and_reports_bad_files_in_one_line(
    finished: Path, tmp_path: Path
) -> None:
    part = _cut(finished, 0.5, tmp_path)
    listed = json.loads(_cli("list", str(tmp_path), "--json").stdout)["recordings"]
    assert [r["finished"] for r in listed] == [False]
    done = _cli("recover", str(part), "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["finished"] is True
    for args in (
        ("info", str(tmp_path / "nope.mcap")),
        ("info", __file__),
        ("list", "/nonexistent"),
    ):
        result = _cli(*args)
        assert result.returncode == 2
        assert len(result.stderr.strip().splitlines()) == 1
        assert "Traceback" not in result.stderr

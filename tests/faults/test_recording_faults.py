"""What a crash leaves of a recording: ``serve`` killed with SIGKILL at random moments, each
``.part`` recovered with ``maps-console recordings recover`` and opened for replay; and a
finished recording torn at random offsets, each tail recovered. The recorder flushes every half
second, so a kill loses at most the last second, and a torn file at most the chunk being
written."""

from __future__ import annotations

import json
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.records import Chunk, MessageIndex
from mcap.stream_reader import StreamReader

from server.recording.catalogue import RecordingError, info, recover
from server.recording.reader import RecordingReader
from tests.console.servers import ServeProcess
from tests.faults.battery import FaultRecorder, count

pytestmark = [pytest.mark.slow, pytest.mark.faults]
KILL_LOSS_S = 1.0
"""The promise (DESIGN.md §7): the writer flushes every half second, the rest is its queue."""


def _recover_cli(part: Path) -> dict[str, object]:
    result = subprocess.run(
        [sys.executable, "-m", "server", "recordings", "recover", str(part), "--json"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)  # type: ignore[no-any-return]


@pytest.mark.timeout(1800)  # 30 starts of serve on a busy machine
def test_a_killed_console_s_recording_is_whole_up_to_its_last_second(
    tmp_path: Path, faults: FaultRecorder
) -> None:
    """serve killed with SIGKILL at random moments: every .part recovers with the command, opens
    for replay by its index, holds every tick from the first to its last without a gap, and its
    last tick is at most a second before the kill."""
    kills = count(3, 30)
    rng = random.Random(9)
    losses_s = []
    for i in range(kills):
        folder = tmp_path / f"run{i}"
        with ServeProcess("--record", str(folder), "--viser-port", "-1") as server:
            time.sleep(rng.uniform(1.0, 4.0))  # a random moment of the match
            killed_ns = time.monotonic_ns()  # the console's log times are this same clock
            server.process.send_signal(signal.SIGKILL)
            server.process.wait(10)
        (part,) = folder.glob("*.mcap.part")
        assert info(part).status == "unfinished"
        recovered = _recover_cli(part)
        assert recovered["finished"] is True
        assert recovered["status"] == "recovered"
        with RecordingReader(Path(str(recovered["path"]))) as reader:
            seqs = [rec.seq for rec in reader.records()]
            last = reader.tick_at(reader.end_ns)
        assert seqs == list(range(seqs[0], seqs[0] + len(seqs))), "a tick is missing"
        assert last is not None
        assert last.seq == seqs[-1]
        losses_s.append((killed_ns - last.t_ns) / 1e9)
    assert max(losses_s) <= KILL_LOSS_S, losses_s
    faults.row(
        "a killed console s recording recovers whole to its last second",
        kills,
        f"at most the last {max(losses_s):.2f} s",
        f"<= {KILL_LOSS_S:g} s",
    )


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real recording of several seconds of a match, finished by SIGTERM."""
    folder = tmp_path_factory.mktemp("finished")
    with ServeProcess("--record", str(folder), "--viser-port", "-1") as server:
        time.sleep(5.0)
        code, _, err = server.terminate()
    assert code == 0, err
    (path,) = folder.glob("*.mcap")
    return path


def test_torn_tails_recover_everything_before_the_chunk_being_written(
    finished: Path, tmp_path: Path, faults: FaultRecorder
) -> None:
    """A finished recording cut at random offsets: each recovers all its complete chunks."""
    tears = count(30, 300)
    data = finished.read_bytes()
    with finished.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None and summary.statistics is not None
    chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    assert len(chunks) >= 3
    total = summary.statistics.message_count
    counts = _messages_per_chunk(finished)
    assert sum(counts) == total and len(counts) == len(chunks)
    rng = random.Random(3)
    worst_lost = 0
    for i in range(tears):
        cut = rng.randrange(1, len(data))
        part = tmp_path / f"tear{i}.mcap.part"
        part.write_bytes(data[:cut])
        # Messages in the chunks wholly before the cut, and in the chunk the cut went through.
        ends = [c.chunk_start_offset + c.chunk_length for c in chunks]
        whole = sum(n for n, end in zip(counts, ends, strict=True) if end <= cut)
        torn = sum(
            n
            for n, c, end in zip(counts, chunks, ends, strict=True)
            if c.chunk_start_offset < cut < end
        )
        try:
            messages = recover(part, tmp_path / f"tear{i}.mcap").messages
        except RecordingError:  # too little left to be an MCAP file at all
            messages = 0
        assert messages >= whole, (cut, messages, whole)
        worst_lost = max(worst_lost, whole + torn - messages)
    biggest = max(counts)
    assert worst_lost <= biggest
    faults.row(
        "MCAP recording torn at a random byte, then recovered",
        tears,
        f"at most {worst_lost} messages (the chunk being written)",
        f"<= 1 chunk ({biggest} messages, about 1 s)",
    )


def _messages_per_chunk(path: Path) -> list[int]:
    """How many messages each chunk holds, in file order (from the message indexes after it)."""
    counts: list[int] = []
    with path.open("rb") as stream:
        for record in StreamReader(stream, emit_chunks=True).records:
            if isinstance(record, Chunk):
                counts.append(0)
            elif isinstance(record, MessageIndex) and counts:
                counts[-1] += len(record.records)
    return counts

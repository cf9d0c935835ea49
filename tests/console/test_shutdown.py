"""SIGTERM on a real ``serve`` process: HALT_ALL on the radio (a real pty), the stream's clients
closed with 1012 and the recording finished, all within half a second."""

from __future__ import annotations

import re
import threading
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from tests.console.servers import ServeProcess
from tests.radio.ptys import PtyEnd

pytestmark = [pytest.mark.slow, pytest.mark.faults]


def test_sigterm_halts_closes_clients_with_1012_and_finishes_the_recording(
    tmp_path: Path,
) -> None:
    radio = PtyEnd()
    try:
        with ServeProcess("--radio", radio.slave_path, "--record", str(tmp_path)) as server:
            closes: list[int] = []
            ready = threading.Event()

            def watch() -> None:
                with connect(f"ws://127.0.0.1:{server.port}/ws/live", open_timeout=10) as ws:
                    try:
                        while True:
                            ws.recv(timeout=10)
                            ready.set()
                    except ConnectionClosed as closed:
                        closes.append(closed.rcvd.code if closed.rcvd else -1)

            viewer = threading.Thread(target=watch)
            viewer.start()
            assert ready.wait(15)
            deadline = time.monotonic() + 10
            while not any(not f.halt_all for _, f in radio.snapshot()):
                assert time.monotonic() < deadline, "no plan reached the radio"
                time.sleep(0.05)
            sent_ns = time.monotonic_ns()
            code, _, err = server.terminate()
            viewer.join(5)
    finally:
        radio.close()
    assert code == 0, err
    halts = [t for t, frame in radio.snapshot() if frame.halt_all and t >= sent_ns]
    assert halts, "no HALT_ALL after SIGTERM"
    assert (halts[0] - sent_ns) / 1e6 < 500
    assert closes == [1012]
    took = re.search(r"stopped in (\d+) ms", err)
    assert took is not None and int(took[1]) <= 500, err
    (recording,) = tmp_path.glob("*.mcap")
    assert not list(tmp_path.glob("*.part"))
    with recording.open("rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count > 50
        events = [m.data for _, _, m in reader.iter_messages(topics=["/events"])]
    assert any(b'"halted"' in e and b"shutdown" in e for e in events)

"""``maps-console radio`` on real ptys, and its one-line errors."""

from __future__ import annotations

import json
import os
import threading
import time

import pytest

from server.cli import main
from server.radio.decoder import FrameDecoder
from tests.radio.golden_frames import GOLDEN_DIR, MATCH_5V5
from tests.radio.ptys import PtyEnd


def test_send_streams_the_demo_and_halts_on_exit(capsys: pytest.CaptureFixture[str]) -> None:
    pty = PtyEnd()
    try:
        code = main(
            ["radio", "send", pty.slave_path, "--baud", "9600", "--seconds", "1.5", "--json"]
        )
        time.sleep(0.1)
        frames = [f for _, f in pty.snapshot()]
    finally:
        pty.close()
    assert code == 0
    records = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert records[-1]["final"] is True
    assert records[-1]["frames_sent"] == len(frames)
    assert records[-1]["dropped_stale"] > 0
    plans = [f for f in frames if not f.halt_all]
    assert 10 <= len(plans) <= 16  # about 9.8 frames/s at 9600 baud for 1.5 s
    assert {r.cmd.value for r in plans[-1].robots} == {"goto", "kick"}
    assert len(plans[-1].robots) == 5
    assert len(plans[-1].opponents_mm) == 5
    assert frames[-1].halt_all
    assert frames[-2].halt_all


def test_listen_prints_frames_and_errors_as_json_lines(
    capsys: pytest.CaptureFixture[str],
) -> None:
    master_fd, slave_fd = os.openpty()
    wire = (GOLDEN_DIR / "frame_v1_5v5.bin").read_bytes()

    def robot_side_noise() -> None:
        time.sleep(0.4)  # pyserial flushes the input when it opens the port
        os.write(master_fd, b"\x01\x02garbage\x00" + wire)

    writer = threading.Thread(target=robot_side_noise)
    writer.start()
    try:
        code = main(["radio", "listen", os.ttyname(slave_fd), "--seconds", "1.0", "--errors"])
    finally:
        writer.join()
        os.close(master_fd)
        os.close(slave_fd)
    out, err = capsys.readouterr()
    lines = [json.loads(line) for line in out.splitlines()]
    assert code == 0
    assert len(lines) == 2
    assert "error" in lines[0]
    frame = {key: value for key, value in lines[1].items() if key != "rx_ns"}
    assert frame == MATCH_5V5.as_dict()
    assert "frames ok 1" in err


def test_decode_explains_a_hex_dump(capsys: pytest.CaptureFixture[str]) -> None:
    wire = (GOLDEN_DIR / "frame_v1_5v5.bin").read_bytes()
    assert main(["radio", "decode", *wire.hex(" ").split()]) == 0
    assert json.loads(capsys.readouterr().out) == MATCH_5V5.as_dict()
    assert FrameDecoder().feed(wire) == [MATCH_5V5]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["radio", "decode", "zz"], "not a hex byte string"),
        (["radio", "decode", "05", "11", "22", "00"], "not a valid v1 frame"),
        (["radio", "send", "/nonexistent/tty", "--seconds", "1"], "cannot open /nonexistent/tty"),
        (["radio", "listen", "nope://x"], "cannot open nope://x"),
        (["radio", "send", "loop://", "--baud", "0"], "--baud"),
        (["radio", "send", "loop://", "--rate-hz", "nan"], "--rate-hz"),
        (["radio", "send", "loop://", "--robots", "300"], "--robots"),
    ],
)
def test_bad_input_is_one_clear_line(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert message in err

"""``maps-console ssl-log``: a log summarised by its index, a recording exported, a log played
over UDP at its pace; bad input as one clear line and exit 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from server.cli import main
from server.league.log import SslLog
from server.league.net import Endpoint, UdpReceiver
from tests.league.test_export import _recording
from tests.league.test_log import _game


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_info_summarises_a_log_and_says_when_it_is_cut(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "game.log"
    _game(path, frames=60)
    code, out, _ = _run(capsys, "ssl-log", "info", str(path), "--json")
    summary = json.loads(out)
    assert code == 0
    assert summary["types"] == {"SSL_REFBOX_2013": 6, "SSL_VISION_2014": 121}
    assert summary["duration_s"] == pytest.approx(59 * 0.016666667, abs=1e-3)
    assert summary["truncated"] is False
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 10])
    code, out, _ = _run(capsys, "ssl-log", "info", str(path))
    assert code == 0 and "(cut short)" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["info", "missing.log"], "cannot read"),
        (["info", "{bad}"], "not an SSL log"),
        (["export", "missing.mcap", "out.log"], "no such recording"),
        (["export", "{bad}", "out.log"], "not a readable recording"),
        (["play", "{log}", "--speed", "0"], "--speed"),
        (["play", "{log}", "--vision", "nowhere"], "--vision"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    bad = tmp_path / "bad.bin"
    bad.write_bytes(b"garbage, not a log or a recording")
    log = tmp_path / "game.log"
    _game(log, frames=2)
    argv = [a.format(bad=bad, log=log).replace("missing", str(tmp_path / "missing")) for a in argv]
    code, _, err = _run(capsys, "ssl-log", *argv)
    lines = err.strip().splitlines()
    assert code == 2
    assert len(lines) == 1 and message in lines[0], err


def test_the_installed_command_exits_2_without_a_traceback(tmp_path: Path) -> None:
    bad = tmp_path / "bad.log"
    bad.write_bytes(b"SSL_LOG_FILE\x00\x00\x00\x07")
    result = subprocess.run(
        [sys.executable, "-m", "server", "ssl-log", "info", str(bad)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 2
    assert (
        result.stderr.strip()
        == f"maps-console: error: {bad}: SSL log version 7, this reader knows 1"
    )


def test_export_writes_a_log_that_reads_back(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    recording = tmp_path / "match.mcap"
    _recording(recording, frames=10)
    out = tmp_path / "match.log"
    code, stdout, _ = _run(capsys, "ssl-log", "export", str(recording), str(out), "--team", "blue")
    assert code == 0 and json.loads(stdout)["frames"] == 10
    with SslLog(out) as log:
        assert len(log) == 11


def test_play_sends_the_log_over_udp(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = tmp_path / "game.log"
    _game(log, frames=30)
    vision = UdpReceiver(Endpoint("127.0.0.1", 0))
    referee = UdpReceiver(Endpoint("127.0.0.1", 0))
    try:
        code, out, _ = _run(
            capsys,
            "ssl-log",
            "play",
            str(log),
            "--vision",
            f"127.0.0.1:{vision.port}",
            "--referee",
            f"127.0.0.1:{referee.port}",
            "--speed",
            "20",
        )
        assert code == 0 and json.loads(out) == {"sent": 1 + 60 + 3}
        assert len(vision.read()) == 61 and len(referee.read()) == 3
    finally:
        vision.close()
        referee.close()

"""The whole path: ``serve`` records 60 simulated seconds while a viewer watches ``/ws/live``
(with working fields); the finished recording replays every frame the viewer got, byte for
byte, in the same order and at the same times."""

from __future__ import annotations

import asyncio
import time
from pathlib import Path

import httpx
import pytest
import websockets

from server.console.replay import ReplaySession
from server.console.wire import decode_frame
from server.recording.reader import RecordingReader
from tests.console.servers import ServeProcess

SIMULATED_S = 60.0
SPEED = 4.0
FIELDS = ["kick_to", "attack_goto/1", "defend_goto/3"]


async def _watch(url: str, base: str, headers: dict[str, str]) -> list[bytes]:
    """Every frame a subscribed viewer gets until the simulated clock passes SIMULATED_S."""
    frames: list[bytes] = []
    async with websockets.connect(url, max_size=None) as ws:
        await ws.recv()  # hello
        await ws.send('{"type": "subscribe", "fields": ' + str(FIELDS).replace("'", '"') + "}")
        async with httpx.AsyncClient() as client:
            response = await client.put(
                f"{base}/api/match/settings", json={"speed": SPEED}, headers=headers
            )
            assert response.status_code == 200, response.text
            deadline = time.monotonic() + SIMULATED_S / SPEED * 6 + 60
            clock_s = 0.0
            while clock_s < SIMULATED_S and time.monotonic() < deadline:
                message = await ws.recv()
                if isinstance(message, bytes):
                    frames.append(message)
                    sim = decode_frame(message)[0].get("sim")
                    clock_s = sim["clock_s"] if sim else 0.0
    assert clock_s >= SIMULATED_S
    return frames


@pytest.mark.slow
def test_serve_records_60_simulated_seconds_that_replay_frame_for_frame(tmp_path: Path) -> None:
    folder = tmp_path / "recordings"
    with ServeProcess("--record", str(folder), "--viser-port", "-1") as serve:
        base = f"http://127.0.0.1:{serve.port}"
        headers = {"Authorization": f"Bearer {serve.token}"}
        frames = asyncio.run(_watch(f"ws://127.0.0.1:{serve.port}/ws/live", base, headers))
        code, _, err = serve.terminate(timeout_s=30)
        assert code == 0, err
    (path,) = folder.glob("*.mcap")
    live = [decode_frame(f) for f in frames]
    with RecordingReader(path) as reader:
        recorded = list(reader.records())
        seqs = [r.seq for r in recorded]
        assert seqs == sorted(seqs)
        assert len(set(seqs)) == len(seqs)
        by_seq = {r.seq: r for r in recorded}
        session = ReplaySession(reader)
        with_grids = 0
        for data, (body, grids) in zip(frames, live, strict=True):
            rec = by_seq[body["seq"]]  # every frame the viewer got was recorded
            assert rec.t_ns == body["t_ns"]
            session.keys = tuple(k for k in FIELDS if k in grids)
            assert session.frame(reader.build(rec)) == data, body["seq"]
            with_grids += bool(grids)
    assert len(frames) > 0.5 * SIMULATED_S / SPEED * 60  # most ticks reached the viewer
    assert with_grids > 0.9 * len(frames)  # and the fields were compared

"""Bad input never reaches outside the recordings folder and never crashes: unknown names and
names with a path in them give 404; garbled, cut and foreign files are listed as damaged with
the reason; a recording from a newer console says so; review mode starts from the CLI."""

from __future__ import annotations

import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import httpx
import orjson
import pytest
from fastapi.testclient import TestClient
from mcap.writer import Writer

from server.console.app import create_app
from server.console.settings import ConsoleSettings
from server.recording.library import Library
from tests.console.servers import TOKEN, URL_LINE
from tests.replay.conftest import Recorded

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def folder(recorded: Recorded, tmp_path_factory: pytest.TempPathFactory) -> Path:
    top = tmp_path_factory.mktemp("bad")
    (top / "secret.mcap").write_bytes(recorded.path.read_bytes())  # outside the folder
    inside = top / "recordings"
    inside.mkdir()
    shutil.copy(recorded.path, inside / "good.mcap")
    data = recorded.path.read_bytes()
    (inside / "cut.mcap").write_bytes(data[: len(data) * 6 // 10])
    (inside / "garbage.mcap").write_bytes(b"\x89MCAP0\r\n" + bytes(range(256)) * 40)
    (inside / "notes.mcap").write_text("these are my notes, not a recording")
    (inside / "empty.mcap").write_bytes(b"")
    with (inside / "future.mcap").open("wb") as stream:
        writer = Writer(stream)
        writer.start()
        schema = writer.register_schema("maps.Tick", "jsonschema", b"{}")
        channel = writer.register_channel("/tick", "json", schema)
        writer.add_metadata("match", {"format": "99", "version": "9.0.0"})
        writer.add_message(channel, log_time=1, data=orjson.dumps({"seq": 0}), publish_time=1)
        writer.finish()  # type: ignore[no-untyped-call]
    return inside


@pytest.fixture(scope="module")
def client(folder: Path) -> Iterator[TestClient]:
    app = create_app(ConsoleSettings(token=TOKEN, viser_port=-1), review=Library(folder))
    with TestClient(app, base_url="http://127.0.0.1") as test_client:
        yield test_client


def test_every_file_is_listed_with_its_state_and_reason(client: TestClient) -> None:
    listing = {r["name"]: r for r in client.get("/api/recordings").json()["recordings"]}
    assert set(listing) == {
        "good.mcap",
        "cut.mcap",
        "garbage.mcap",
        "notes.mcap",
        "empty.mcap",
        "future.mcap",
    }
    assert listing["good.mcap"]["status"] == "finished"
    for name in ("cut.mcap", "garbage.mcap", "notes.mcap", "empty.mcap"):
        assert listing[name]["status"] == "damaged", name
        assert listing[name]["reason"], name
    assert "not an MCAP file" in listing["notes.mcap"]["reason"]
    assert "newer version" in listing["future.mcap"]["reason"]
    assert "9.0.0" in listing["future.mcap"]["reason"]


@pytest.mark.parametrize(
    "name", ["cut.mcap", "garbage.mcap", "notes.mcap", "empty.mcap", "future.mcap"]
)
def test_a_file_that_cannot_be_replayed_answers_409_with_the_reason(
    client: TestClient, name: str
) -> None:
    for path in ("frame?t_ns=0", "events"):
        response = client.get(f"/api/recordings/{name}/{path}")
        assert response.status_code == 409, (name, path, response.text)
        assert response.json()["detail"]
    with client.websocket_connect(f"ws://127.0.0.1/ws/replay?name={name}") as ws:
        message = ws.receive_json()
        assert message["type"] == "error"


@pytest.mark.parametrize(
    "name",
    [
        "nope.mcap",
        "..%2Fsecret.mcap",
        "%2E%2E%2Fsecret.mcap",
        "..",
        "%2Fetc%2Fpasswd",
        "good.mcap%00",
        ".mcap",
    ],
)
def test_unknown_names_and_names_with_a_path_give_404(client: TestClient, name: str) -> None:
    response = client.get(f"/api/recordings/{name}/events")
    assert response.status_code == 404, response.text
    response = client.post(f"/api/recordings/{name}/whatif", json={})
    assert response.status_code == 404
    with client.websocket_connect(f"ws://127.0.0.1/ws/replay?name={name}") as ws:
        assert ws.receive_json()["type"] == "error"


def test_a_path_outside_the_folder_is_never_read(client: TestClient) -> None:
    for raw in (
        "/api/recordings/../secret.mcap/events",
        "/api/recordings/..%2Fsecret.mcap/frame?t_ns=0",
    ):
        response = client.get(raw)
        assert response.status_code == 404
    with client.websocket_connect("ws://127.0.0.1/ws/replay?name=../secret.mcap") as ws:
        assert ws.receive_json()["type"] == "error"


def test_replay_serves_a_folder_in_review_mode_without_a_loop(folder: Path) -> None:
    process = subprocess.Popen(
        [sys.executable, "-m", "server", "replay", str(folder), "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    try:
        assert process.stdout is not None
        match = URL_LINE.search(process.stdout.readline())
        assert match is not None
        base = f"http://127.0.0.1:{match[1]}"
        health = httpx.get(f"{base}/api/health").json()
        assert health["mode"] == "review"
        assert health["loop_alive"] is False
        names = [r["name"] for r in httpx.get(f"{base}/api/recordings").json()["recordings"]]
        assert "good.mcap" in names
        assert httpx.get(f"{base}/api/state").status_code == 503  # no live match here
        assert httpx.get(f"{base}/").status_code == 200
    finally:
        process.terminate()
        _, err = process.communicate(timeout=20)
    assert "Traceback" not in err


@pytest.mark.parametrize("args", [["missing-folder"], ["README.md"]])
def test_replay_of_something_that_is_not_recordings_is_one_line(args: list[str]) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "server", "replay", *args, "--port", "0"],
        check=False,
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=60,
    )
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1

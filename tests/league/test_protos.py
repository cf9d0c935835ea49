"""The generated protobuf modules are what the build makes from the .proto files in the tree
(so an edited .proto without ``make protos`` fails here, not in a match)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import server.league.proto as proto_package

ROOT = Path(__file__).resolve().parents[2]
PROTO_DIR = Path(proto_package.__file__).parent


def test_generated_modules_match_the_proto_files(tmp_path: Path) -> None:
    protos = sorted(PROTO_DIR.glob("*.proto"))
    assert len(protos) == 10
    sources = [str(p.relative_to(ROOT)) for p in protos]
    subprocess.run(
        [
            sys.executable,
            "-m",
            "grpc_tools.protoc",
            "-I",
            ".",
            f"--python_out={tmp_path}",
            *sources,
        ],
        cwd=ROOT,
        check=True,
    )
    for proto in protos:
        generated = PROTO_DIR / f"{proto.stem}_pb2.py"
        fresh = tmp_path / generated.relative_to(ROOT)
        assert generated.read_bytes() == fresh.read_bytes(), f"{generated.name}: run make protos"


def test_the_messages_keep_the_leagues_field_numbers() -> None:
    """Spot checks of the wire contract against the league's published definitions."""
    from server.league.proto.ssl_gc_referee_message_pb2 import Referee
    from server.league.proto.ssl_vision_detection_pb2 import SSL_DetectionFrame, SSL_DetectionRobot
    from server.league.proto.ssl_vision_wrapper_pb2 import SSL_WrapperPacket

    def numbers(message: type) -> dict[str, int]:
        return {f.name: f.number for f in message.DESCRIPTOR.fields}  # type: ignore[attr-defined]

    assert numbers(SSL_WrapperPacket) == {"detection": 1, "geometry": 2, "source": 3}
    assert numbers(SSL_DetectionFrame)["t_capture_camera"] == 8
    assert numbers(SSL_DetectionFrame)["robots_blue"] == 7
    assert numbers(SSL_DetectionRobot)["height"] == 8
    ref = numbers(Referee)
    assert (ref["blue_team_on_positive_half"], ref["game_events"], ref["status_message"]) == (
        10,
        16,
        20,
    )
    assert Referee.Command.Value("BALL_PLACEMENT_BLUE") == 17

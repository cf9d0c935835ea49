"""docker-compose.yml and the Dockerfile, checked statically (no Docker engine runs here):
services, ports, volumes, health checks against /api/health, and commands the CLI accepts."""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path
from typing import Any

import pytest
import yaml

from server.cli import build_parser

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def compose() -> dict[str, Any]:
    data: dict[str, Any] = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
    return data


def _serve_args(command: list[str]) -> Any:
    assert command[0] == "maps-console"
    args = build_parser().parse_args(command[1:])
    assert args.command == "serve"
    return args


def _published(service: dict[str, Any]) -> tuple[str, int, int]:
    (mapping,) = service["ports"]
    host_ip, host_port, container_port = mapping.split(":")
    return host_ip, int(host_port), int(container_port)


@pytest.mark.parametrize("name", ["console", "hardware"])
def test_each_service_serves_what_it_publishes_and_checks_its_health(
    compose: dict[str, Any], name: str
) -> None:
    service = compose["services"][name]
    args = _serve_args(service["command"])
    host_ip, host_port, container_port = _published(service)
    assert host_ip == "127.0.0.1"  # never on the host's other interfaces
    assert args.port == container_port == host_port  # the page's own Origin is then allowed
    assert args.host == "0.0.0.0"  # inside the container, reachable through the published port
    assert args.record == "/app/recordings"
    assert any(v.split(":")[1] == "/app/recordings" for v in service["volumes"])
    check = " ".join(service["healthcheck"]["test"])
    assert f"127.0.0.1:{container_port}/api/health" in check
    assert service["stop_signal"] == "SIGTERM"


def test_the_console_runs_the_simulator_by_default(compose: dict[str, Any]) -> None:
    console = compose["services"]["console"]
    assert "profiles" not in console
    args = _serve_args(console["command"])
    assert args.source == "sim" and args.radio == "sim"


def test_the_hardware_profile_maps_a_serial_device_and_a_camera(compose: dict[str, Any]) -> None:
    hardware = compose["services"]["hardware"]
    assert hardware["profiles"] == ["hardware"]
    args = _serve_args(hardware["command"])
    devices = {d.split(":")[1] for d in hardware["devices"]}
    assert args.radio in devices and args.radio.startswith("/dev/tty")
    camera = re.fullmatch(r"camera:(\d+)", args.source)
    assert camera is not None and f"/dev/video{camera[1]}" in devices
    assert args.calibration is not None
    config = next(v for v in hardware["volumes"] if v.split(":")[1] == "/app/config")
    assert args.calibration.startswith("/app/config/") and config.endswith(":ro")


def test_the_dockerfile_matches_the_cli_and_the_compose_file(compose: dict[str, Any]) -> None:
    text = (ROOT / "Dockerfile").read_text().replace("\\\n", " ")
    lines = [line.strip() for line in text.splitlines() if line.strip() and line[0] != "#"]
    instructions = {line.split()[0] for line in lines}
    assert {"FROM", "WORKDIR", "COPY", "RUN", "EXPOSE", "HEALTHCHECK", "CMD"} <= instructions
    cmd = json.loads(next(line for line in lines if line.startswith("CMD "))[4:])
    args = _serve_args(cmd)
    assert cmd == compose["services"]["console"]["command"]
    expose = next(line for line in lines if line.startswith("EXPOSE "))
    assert int(expose.split()[1]) == args.port
    health = next(line for line in lines if line.startswith("HEALTHCHECK "))
    assert f"127.0.0.1:{args.port}/api/health" in health
    copied = {shlex.split(line)[1] for line in lines if line.startswith("COPY ")}
    assert {"server", "web"} <= copied and any("requirements.lock" in c for c in copied)
    for path in ("server", "web", "requirements.lock", "pyproject.toml"):
        assert (ROOT / path).exists()
    assert any("requirements.lock" in line for line in lines if line.startswith("RUN "))
    # The dashboard is compiled from the locked npm packages, and the image gets the result.
    assert any("npm ci" in line and "npm run build" not in line for line in lines)
    assert any("npm run build" in line for line in lines if line.startswith("RUN "))
    assert any(line.startswith("COPY --from=") and "web/dist" in line for line in lines)
    ignored = (ROOT / ".dockerignore").read_text().split()
    assert {".venv", "web/node_modules", ".git"} <= set(ignored)

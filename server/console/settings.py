"""Typed settings of ``serve``: command-line flags over ``MAPS_CONSOLE_*`` environment variables.

Built with pydantic-settings, so every value is checked once, at start-up, with a message naming
the setting (``MAPS_CONSOLE_PORT``: input should be less than or equal to 65535).
"""

from __future__ import annotations

import ipaddress
import secrets
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, field_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

from server.console.sources import parse_source
from server.errors import UserError
from server.league.net import parse_endpoint
from server.sim.opponents import LAYOUTS

ENV_PREFIX = "MAPS_CONSOLE_"
Opponents = Literal[LAYOUTS]  # type: ignore[valid-type]
"""A simulated opposition preset (``server.sim.opponents``)."""
Profile = Literal["modern", "rr98"]
"""A simulated robot profile (``server.sim.profile.PROFILES``)."""
SIM = "sim"
SSLSIM = "sslsim:"


def _league_endpoint(text: str, default_host: str, shape: str) -> None:
    try:
        parse_endpoint(text, default_host, "")
    except UserError:
        raise ValueError(f"expected {shape}, got {text!r}") from None


class ConsoleSettings(BaseSettings):
    """Everything ``serve`` needs to start; DESIGN.md §3 gives the flags."""

    model_config = SettingsConfigDict(env_prefix=ENV_PREFIX, extra="forbid", frozen=True)

    host: str = "127.0.0.1"
    port: int = Field(8000, ge=0, le=65535)
    source: str = SIM
    """sim | camera:N | video:PATH | frames:DIR | ssl[:[GROUP:]PORT] (checked by
    ``parse_source``)"""
    radio: Literal["sim"] | str = SIM
    """sim, a serial device path (/dev/ttyUSB0, COM3) or pyserial URL (socket://host:port), or
    sslsim:HOST:PORT (a league simulator's robot control port)"""
    baud: int = Field(115200, gt=0, le=4_000_000)
    record: Path | None = Path("recordings")
    """Folder for MCAP recordings; None: recording off."""
    token: str = ""
    """Guards every route that changes the match; empty: a random one at start-up."""
    fps: float = Field(60.0, gt=0, le=1000)
    """Camera rate for the simulator and frame folders."""
    calibration: Path | None = None
    initial: Path | None = None
    opponents: Opponents = "stationary"
    profile: Profile = "modern"
    """The simulated robots (``server.sim.profile``): modern, or rr98 (the paper's)."""
    seed: int = Field(0, ge=0)
    stale_after_ms: float = Field(250.0, gt=0, le=10_000)
    fresh_frames_to_resume: int = Field(5, ge=1, le=1000)
    presets: Path = Path("presets")
    """Folder for named parameter presets (JSON files) saved from the dashboard."""
    tuning: Path = Path("tuning")
    """Folder for the journals and plots of tunes started from the console."""
    calibrations: Path = Path("calibrations")
    """Folder for camera calibrations (versioned JSON) saved from the calibration page."""
    viser_port: int = Field(8080, ge=-1, le=65535)
    """Port of the viser 3D view on 127.0.0.1 (0: any free port; -1: no 3D view)."""
    allowed_origins: tuple[str, ...] = ()
    """Extra browser origins allowed on WebSockets (the console's own is always allowed)."""
    allowed_hosts: tuple[str, ...] = ()
    """Extra names the Host header may carry (loopback and the bound address always may)."""
    max_body_bytes: int = Field(64 * 1024, ge=1024, le=64 * 1024 * 1024)
    """Largest request body read (the calibration page's routes take 1 MiB, or this if more)."""
    team: Literal["yellow", "blue"] = "yellow"
    """Our colour in league vision and to a league simulator (docs/league.md)."""
    referee: str | None = None
    """[GROUP:]PORT of the game controller's referee messages (with ``--source ssl``)."""
    ssl_out: str | None = None
    """[GROUP:]PORT where our own vision goes out as league vision packets."""
    ssl_interface: str = "0.0.0.0"
    """The interface (its IPv4 address) league multicast is joined on and sent from."""

    @field_validator("source")
    @classmethod
    def _source(cls, value: str) -> str:
        try:
            return str(parse_source(value))
        except UserError as error:
            raise ValueError(str(error).removeprefix(f"--source {value!r}: ")) from None

    @field_validator("radio")
    @classmethod
    def _radio(cls, value: str) -> str:
        if value.startswith(SSLSIM):
            _league_endpoint(value.removeprefix(SSLSIM), "", "sslsim:HOST:PORT")
            return value
        port = value.startswith(("/", "COM")) or "://" in value
        if value != SIM and not (port and value.isprintable() and value.strip() == value):
            raise ValueError(
                "expected sim, a serial device path (/dev/ttyUSB0, COM3), a pyserial URL "
                "(socket://host:port) or sslsim:HOST:PORT"
            )
        return value

    @field_validator("referee", "ssl_out")
    @classmethod
    def _endpoint(cls, value: str | None) -> str | None:
        if value is not None:
            _league_endpoint(value, "224.5.23.1", "[GROUP:]PORT")
        return value

    @field_validator("ssl_interface")
    @classmethod
    def _interface(cls, value: str) -> str:
        try:
            ipaddress.IPv4Address(value)
        except ValueError:
            raise ValueError(f"expected an interface's IPv4 address, got {value!r}") from None
        return value

    @field_validator("token")
    @classmethod
    def _token(cls, value: str) -> str:
        if value and (len(value) < 8 or not value.isprintable() or " " in value):
            raise ValueError("a token must be at least 8 printable characters without spaces")
        return value

    def with_token(self) -> ConsoleSettings:
        """These settings with a token: the given one, or a fresh random one."""
        if self.token:
            return self
        return self.model_copy(update={"token": secrets.token_urlsafe(18)})

    def dashboard_url(self, port: int | None = None) -> str:
        host = "127.0.0.1" if self.host in ("0.0.0.0", "") else self.host
        if ":" in host:
            host = f"[{host}]"
        return f"http://{host}:{self.port if port is None else port}/?token={self.token}"


def load_settings(**overrides: Any) -> ConsoleSettings:
    """Settings from the environment with explicit overrides (None means "not given")."""
    given = {key: value for key, value in overrides.items() if value is not None}
    try:
        return ConsoleSettings(**given)
    except ValidationError as error:
        first = error.errors()[0]
        where = ".".join(str(part) for part in first["loc"]) or "settings"
        message = first["msg"].removeprefix("Value error, ")
        raise UserError(f"setting {where} ({ENV_PREFIX}{where.upper()}): {message}") from None

"""``serve``'s typed settings: a value outside a closed set is refused in one line naming it."""

from __future__ import annotations

import re
from typing import get_args

import pytest

from server.console.settings import Profile, load_settings
from server.console.sim_source import SimSource
from server.errors import UserError
from server.sim.profile import PROFILE_NAMES


@pytest.mark.parametrize(
    ("setting", "value", "why"),
    [
        ("MAPS_CONSOLE_SOURCE", "webcam", "source (MAPS_CONSOLE_SOURCE): expected sim, camera:N"),
        ("MAPS_CONSOLE_SOURCE", "camera:front", "device number"),
        ("MAPS_CONSOLE_RADIO", "Sim", "radio (MAPS_CONSOLE_RADIO): expected sim, a serial device"),
        ("MAPS_CONSOLE_OPPONENTS", "nobody", "opponents (MAPS_CONSOLE_OPPONENTS): Input should be"),
        ("MAPS_CONSOLE_PROFILE", "rr99", "profile (MAPS_CONSOLE_PROFILE): Input should be"),
    ],
)
def test_a_value_outside_a_closed_set_is_named(
    monkeypatch: pytest.MonkeyPatch, setting: str, value: str, why: str
) -> None:
    monkeypatch.setenv(setting, value)
    with pytest.raises(UserError, match=re.escape(why)) as refused:
        load_settings()
    assert "\n" not in str(refused.value)


@pytest.mark.parametrize("radio", ["sim", "/dev/ttyUSB0", "COM3", "socket://127.0.0.1:9000"])
def test_the_radio_is_sim_a_device_or_a_url(radio: str) -> None:
    assert load_settings(radio=radio).radio == radio


@pytest.mark.parametrize("source", ["sim", "camera:0", "video:match.mp4", "frames:stills"])
def test_every_source_kind_is_taken(source: str) -> None:
    assert load_settings(source=source).source == source


def test_serve_profile_picks_the_simulated_robots() -> None:
    assert get_args(Profile) == PROFILE_NAMES
    assert load_settings().profile == "modern"
    source = SimSource(profile=load_settings(profile="rr98").profile)
    try:
        firmware = source.simulator.match.firmware[2].config
        assert not firmware.kicker
        assert firmware.teammate_radius_m is not None and firmware.teammate_radius_m > 0.2
    finally:
        source.close()

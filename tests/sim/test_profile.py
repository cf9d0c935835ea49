"""Robot profiles: rr98 has no kicker (a kick is the drive through the ball), keeps a robot's
width from team-mates, sees and hears at its configured rates; both profiles are deterministic."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pytest

from server.sim.engine import Match
from server.sim.profile import MODERN, RR98, RobotProfile
from server.sim.session import SessionConfig, run_session
from server.world import Command, Mode, Plan, RobotPlan, WorldState


def _plan(orders: dict[int, tuple[Command, float, float]]) -> Callable[[WorldState], Plan]:
    """Robots in ``orders`` get their command; the rest halt where they stand."""

    def plan(world: WorldState) -> Plan:
        robots = []
        for r in world.home:
            command, x, y = orders.get(r.id, (Command.HALT, r.x_m, r.y_m))
            robots.append(RobotPlan(r.id, r.role, command, x, y))
        return Plan(Mode.ATTACK, None, tuple(robots))

    return plan


def _match(
    profile: RobotProfile,
    orders: dict[int, tuple[Command, float, float]],
    opponents: str = "none",
) -> Match:
    plan = _plan(orders)
    return Match(profile.match_config(opponents), plan, np.random.default_rng(1))


@pytest.mark.parametrize("profile", [MODERN, RR98], ids=["modern", "rr98"])
def test_a_kick_moves_the_ball_towards_the_goal_and_only_modern_fires_a_kicker(
    profile: RobotProfile,
) -> None:
    # The centre (at -0.20, 0) is told to kick the ball on the centre spot at the goal.
    match = _match(profile, {4: (Command.KICK, 1.37, 0.0)})
    best_x = 0.0
    while match.referee.clock_s < 4.0 and match.metrics.goals_for == 0:
        match.step()
        best_x = max(best_x, match.physics.ball_state()[0])
    assert match.metrics.goals_for == 1 or best_x > 0.5
    if profile.kicker:
        assert match.kicks >= 1
    else:
        assert match.kicks == 0


def _closest_gap_m(profile: RobotProfile) -> float:
    """The left wing told to a spot 0.2 m from the standing centre robot (at -0.20, 0): the
    least centre distance between them less a robot's width."""
    match = _match(profile, {2: (Command.GOTO, -0.40, -0.15)})
    least = math.inf
    while match.referee.clock_s < 5.0:
        match.step()
        a, b = match.physics.home_state(2), match.physics.home_state(4)
        least = min(least, math.hypot(a[0] - b[0], a[1] - b[1]) - 0.15)
    return least


def test_rr98_keeps_about_a_robot_width_from_team_mates_where_modern_closes_in() -> None:
    assert _closest_gap_m(RR98) >= 0.8 * RR98.teammate_gap_m
    assert _closest_gap_m(MODERN) < 0.5 * RR98.teammate_gap_m


@pytest.mark.parametrize(
    ("profile", "vision_frames", "radio_frames"),
    [
        # 25 fps vision; rr98's 38-byte packet is 39.6 ms on the air at 9600 bps: every plan
        # goes out.
        (RR98, 250, 250),
        # Our frame v1 on the air instead: with five blocks 98 bytes, 102 ms at 9600 bps.
        (replace(RR98, radio_packet_bytes=0), 250, 98),
        # 6 fps vision with the frame v1: the radio keeps up, one frame per vision frame.
        (replace(RR98, vision_fps=6.0, radio_packet_bytes=0), 60, 60),
        # No baud rate: every vision frame reaches the robots at once.
        (MODERN, 250, 250),
    ],
    ids=["rr98", "rr98-frame-v1", "rr98-frame-v1-6fps", "modern"],
)
def test_vision_and_radio_run_at_the_configured_rates(
    profile: RobotProfile, vision_frames: int, radio_frames: int
) -> None:
    match = _match(profile, {}, opponents="stationary")
    for _ in range(1000):  # ten seconds of physics
        match.step()
    assert abs(match.frames_seen - vision_frames) <= 1
    # Within two: the last frame may still be on the air, and one slot waits for vision.
    assert abs(match.frames_sent - radio_frames) <= 2


@pytest.mark.parametrize("profile", [MODERN, RR98], ids=["modern", "rr98"])
def test_each_profile_is_deterministic_per_seed(profile: RobotProfile) -> None:
    config = SessionConfig(coordination=True, minutes=0.25, seed=3, profile=profile)
    first = run_session(config)
    assert run_session(config) == first
    assert run_session(replace(config, seed=4)) != first


def test_a_profile_rejects_a_bad_quantity_by_name() -> None:
    with pytest.raises(ValueError, match="vision_fps"):
        replace(RR98, vision_fps=0.5)
    with pytest.raises(ValueError, match="drive_through_mps"):
        replace(RR98, drive_through_mps=0.0)
    with pytest.raises(ValueError, match="radio_packet_bytes"):
        replace(RR98, radio_packet_bytes=-1)


@pytest.mark.parametrize("decel_mps2", [0.4, 0.8])
def test_the_carpet_of_a_profile_sets_how_far_a_rolled_ball_goes(decel_mps2: float) -> None:
    match = _match(replace(RR98, ball_rolling_decel_mps2=decel_mps2), {})
    match.physics.teleport_ball(-0.9, 0.5, 1.0, 0.0)  # along the top, clear of every robot
    for _ in range(400):
        match.physics.step()
    rolled_m = match.physics.ball_state()[0] + 0.9
    assert rolled_m == pytest.approx(1.0**2 / (2.0 * decel_mps2), rel=0.05)

"""Properties: our world out as league packets and read back is the same world (ids, positions
to the millimetre, headings, in either colour and on either half); no datagram ever raises."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from server.field import FieldSpec
from server.league.encode import detection_packet, geometry_packet
from server.league.roles import assign_roles, field_roles
from server.league.view import LeagueView, TeamColour
from server.league.vision import LeagueVision
from server.world import Ball, HomeRobot, Opponent, Role, WorldState

FIELD = FieldSpec(12.0, 9.0, 1.8, 0.18, nx=60, ny=45)
coord_x = st.floats(-5.9, 5.9)
coord_y = st.floats(-4.4, 4.4)


@st.composite
def worlds(draw: st.DrawFn) -> WorldState:
    ids = draw(st.lists(st.integers(0, 15), min_size=1, max_size=11, unique=True))
    roles = assign_roles(ids)
    home = []
    taken: list[tuple[float, float]] = []
    for robot_id in ids:
        x, y = draw(coord_x), draw(coord_y)
        if any(math.dist((x, y), p) < 0.2 for p in taken):
            continue  # league robots are 18 cm across: never on top of each other
        taken.append((x, y))
        theta = draw(st.floats(-math.pi, math.pi - 1e-6))
        home.append(HomeRobot(robot_id, x, y, theta, roles[robot_id]))
    opponents = []
    for _ in range(draw(st.integers(0, 6))):
        x, y = draw(coord_x), draw(coord_y)
        if all(math.dist((x, y), p) >= 0.2 for p in taken):
            taken.append((x, y))
            opponents.append(Opponent(x, y))
    ball = Ball(draw(coord_x), draw(coord_y))
    return WorldState(ball, tuple(home), tuple(opponents), FIELD)


@settings(max_examples=60, deadline=None)
@given(world=worlds(), colour=st.sampled_from(TeamColour), flip=st.booleans())
def test_our_packets_read_back_as_the_same_world(
    world: WorldState, colour: TeamColour, flip: bool
) -> None:
    view = LeagueView(colour, flip)
    reader = LeagueVision(colour)
    blue_on_positive = flip == (colour is TeamColour.BLUE)
    reader.set_side(blue_on_positive)
    assert reader.view == view
    reader.feed(geometry_packet(world.field), 0)
    t0 = 1_700_000_000.0
    for i in range(3):  # a still world, three frames
        packet = detection_packet(world, view, frame_number=i, t_capture_s=t0 + i / 60, t_sent_s=t0)
        assert reader.feed(packet, 10**12 + i * 16_666_667) is not None
        reader.step()
    seen = reader.world()
    assert seen.field.length_m == FIELD.length_m and seen.field.width_m == FIELD.width_m
    assert [r.id for r in seen.home] == sorted(r.id for r in world.home)
    for robot in world.home:
        back = seen.robot(robot.id)
        assert back is not None
        assert (back.x_m, back.y_m) == pytest.approx((robot.x_m, robot.y_m), abs=1e-3)
        assert math.cos(back.theta_rad - robot.theta_rad) > 1 - 1e-6
    assert len(seen.opponents) == len(world.opponents)
    assert seen.ball is not None and world.ball is not None
    assert (seen.ball.x_m, seen.ball.y_m) == pytest.approx(
        (world.ball.x_m, world.ball.y_m), abs=1e-3
    )


@settings(max_examples=300, deadline=None)
@given(data=st.binary(max_size=300))
def test_no_datagram_raises(data: bytes) -> None:
    vision = LeagueVision(TeamColour.YELLOW)
    vision.feed(data, 0)
    vision.step()
    vision.world()
    assert vision.counts.received == 1


@pytest.mark.parametrize("n", [1, 5, 6, 11])
def test_roles_for_a_team_of_any_size(n: int) -> None:
    roles = assign_roles(range(3, 3 + n), goalie_id=4 if n > 1 else None)
    assert sum(r is Role.GOALIE for r in roles.values()) == 1
    assert roles[4 if n > 1 else 3] is Role.GOALIE
    assert sorted(r for r in roles.values() if r is not Role.GOALIE) == sorted(field_roles(n - 1))
    if n == 11:
        counts = {role: list(roles.values()).count(role) for role in Role}
        assert counts == {
            Role.GOALIE: 1,
            Role.DEFENDER: 3,
            Role.LEFT_WING: 2,
            Role.RIGHT_WING: 2,
            Role.CENTRE: 3,
        }
    if n == 6:
        assert list(field_roles(5)).count(Role.DEFENDER) == 2

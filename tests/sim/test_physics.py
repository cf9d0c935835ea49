"""Physics properties: walls hold everything but the ball into a goal; rolling matches theory."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from server.field import DEFAULT_FIELD
from server.sim.physics import Physics, PhysicsConfig

HALF_L, HALF_W = DEFAULT_FIELD.half_length_m, DEFAULT_FIELD.half_width_m
SLOP_M = 0.003  # contact solver penetration allowance at rest
# Contacts are found once shapes overlap, so an impact may sink in by one step's travel
# (1.2 m/s for 10 ms) before the solver pushes it back out.
IMPACT_M = 1.2 * PhysicsConfig().dt_s + SLOP_M


def _corners(physics: Physics, index: int) -> list[tuple[float, float]]:
    pose = physics.home_pose(index)
    half = physics.config.robot_size_m / 2.0
    c, s = math.cos(pose.theta_rad), math.sin(pose.theta_rad)
    return [
        (pose.x_m + c * dx - s * dy, pose.y_m + s * dx + c * dy)
        for dx in (-half, half)
        for dy in (-half, half)
    ]


def test_rolling_ball_stops_within_five_percent_of_theory() -> None:
    physics = Physics()
    physics.teleport_ball(-1.0, 0.0, 1.0, 0.0)
    for _ in range(600):
        physics.step()
    x_m, _, vx, _ = physics.ball_state()
    theory_m = 1.0**2 / (2.0 * physics.config.rolling_decel_mps2)
    assert vx == 0.0
    assert abs((x_m + 1.0) - theory_m) <= 0.05 * theory_m


def test_ball_rolled_at_goal_ends_inside_it_and_at_wall_bounces_back() -> None:
    physics = Physics()
    physics.teleport_ball(1.0, 0.0, 1.5, 0.0)
    for _ in range(300):
        physics.step()
    x_m, y_m, _, _ = physics.ball_state()
    assert DEFAULT_FIELD.inside_goal(x_m, y_m)
    physics.teleport_ball(1.0, 0.5, 1.5, 0.0)  # beside the goal: the end wall
    for _ in range(150):
        physics.step()
    _, _, vx, _ = physics.ball_state()
    assert vx < 0.0


@settings(max_examples=12, deadline=None)
@given(
    wheels=st.lists(st.tuples(st.floats(-1.2, 1.2), st.floats(-1.2, 1.2)), min_size=5, max_size=5),
    ball_v=st.tuples(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0)),
)
def test_nothing_leaves_the_walls_but_the_ball_into_a_goal(
    wheels: list[tuple[float, float]], ball_v: tuple[float, float]
) -> None:
    physics = Physics()
    starts = [(-1.0, 0.0), (-0.5, 0.4), (0.0, -0.4), (0.5, 0.0), (1.0, 0.3)]
    for x, y in starts:
        physics.add_home_robot(x, y, 0.0)
    physics.add_block(0.9, -0.3)
    physics.teleport_ball(0.0, 0.0, *ball_v)
    for step in range(400):
        for index, (left, right) in enumerate(wheels):
            # Reverse every second so robots also drive back into what they left.
            sign = 1.0 if (step // 100) % 2 == 0 else -1.0
            physics.drive_home(index, sign * left, sign * right)
        physics.step()
        if step % 20 == 0:
            for index in range(len(starts)):
                for cx, cy in _corners(physics, index):
                    assert abs(cx) <= HALF_L + IMPACT_M and abs(cy) <= HALF_W + IMPACT_M
            bx, by, _, _ = physics.ball_state()
            assert DEFAULT_FIELD.inside_walls(bx, by) or DEFAULT_FIELD.inside_goal(bx, by)


def test_kicker_fires_only_at_a_ball_in_front_and_within_reach() -> None:
    physics = Physics()
    physics.add_home_robot(0.0, 0.0, 0.0)
    front = physics.config.robot_size_m / 2 + physics.config.ball_radius_m
    physics.teleport_ball(-front - 0.005, 0.0)  # behind the robot
    assert not physics.kick_home(0)
    physics.teleport_ball(front + 0.005, 0.0)
    assert physics.kick_home(0)
    _, _, vx, vy = physics.ball_state()
    assert math.isclose(vx, physics.config.kick_speed_mps, rel_tol=1e-6)
    assert vy == 0.0


def test_a_robot_driving_into_a_block_is_really_stopped() -> None:
    physics = Physics(PhysicsConfig())
    physics.add_home_robot(0.0, 0.0, 0.0)
    physics.add_block(0.16, 0.0)
    for _ in range(300):
        physics.drive_home(0, 1.0, 1.0)
        physics.step()
    pose = physics.home_pose(0)
    assert pose.x_m < 0.16 - physics.config.robot_size_m + SLOP_M
    assert physics.contacts.touching[0] == 1

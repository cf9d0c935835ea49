"""The health monitor and reallocation (docs/planner.md, "RobotHealth and reallocation"), on
sequences of worlds in which the robots that are alive drive towards their targets."""

from __future__ import annotations

import itertools
import math

import pytest

from server.maps.health import FAIL_NS, KICK_NS, SUSPECT_NS
from server.maps.params import DEFAULT_PARAMS
from server.maps.planner import Planner
from server.world import Ball, Command, HomeRobot, Mode, Opponent, RobotHealth, Role, WorldState

FRAME_NS = 50_000_000  # 20 frames a second
SPEED_MPS = 0.8
OFF = DEFAULT_PARAMS.updated({"reallocation": 0.0})


def _team(*robots: tuple[int, float, float, Role]) -> tuple[HomeRobot, ...]:
    return tuple(HomeRobot(i, x, y, 0.0, role) for i, x, y, role in robots)


FULL_TEAM = _team(
    (0, -1.25, 0.0, Role.GOALIE),
    (1, -0.7, 0.0, Role.DEFENDER),
    (2, -0.2, 0.45, Role.LEFT_WING),
    (3, -0.2, -0.45, Role.RIGHT_WING),
    (4, 0.1, 0.0, Role.CENTRE),
)


def play(planner, home, ball, opponents, seconds, *, dead=(), stuck_kicker=False):
    """Plan frame by frame; every robot not in ``dead`` drives towards its target (a kicker
    towards the ball, unless ``stuck_kicker``). Returns every plan."""
    plans = []
    positions = {r.id: (r.x_m, r.y_m) for r in home}
    for frame in range(int(seconds * 1e9 / FRAME_NS)):
        robots = tuple(HomeRobot(r.id, *positions[r.id], 0.0, r.role) for r in home)
        world = WorldState(Ball(*ball), robots, tuple(Opponent(*o) for o in opponents),
                           t_ns=frame * FRAME_NS)  # fmt: skip
        plan = planner.step(world)
        plans.append(plan)
        for robot in plan.robots:
            if robot.id in dead or (robot.command is Command.KICK and stuck_kicker):
                continue
            goal = ball if robot.command is Command.KICK else (robot.target_x_m, robot.target_y_m)
            x, y = positions[robot.id]
            d = math.dist((x, y), goal)
            step = min(d, SPEED_MPS * FRAME_NS / 1e9)
            if robot.command is Command.KICK:
                step = min(step, max(0.0, d - 0.1))  # a kicker stops at the ball
            if d > 0:
                positions[robot.id] = (x + (goal[0] - x) / d * step, y + (goal[1] - y) / d * step)
    return plans


def _health(plan, robot_id):
    return plan.for_robot(robot_id).health


def _marks(target, opponent, goal=(-1.37, 0.0)):
    """A target on the line from the opponent to our goal, within 0.15 m of it, marks it."""
    ox, oy = opponent
    gx, gy = goal
    vx, vy = gx - ox, gy - oy
    t = max(0.0, min(1.0, ((target[0] - ox) * vx + (target[1] - oy) * vy) / (vx * vx + vy * vy)))
    return (
        math.dist(target, (ox + t * vx, oy + t * vy)) < 0.15 and math.dist(target, opponent) < 0.6
    )


# A defence: the ball with them, one attacker unmarked in midfield unless our defender marks it.
BALL = (0.5, 0.3)
OPPONENTS = ((0.55, 0.25), (-0.3, -0.2), (0.9, -0.4))


@pytest.mark.parametrize("use_fast", [True, False])
def test_a_dead_defender_is_found_and_its_opponent_marked_again(use_fast):
    # The RoboCup'98 final (paper 4.1): a robot fails in defence and leaves an opponent unmarked.
    planner = Planner(use_fast=use_fast)
    warm = play(planner, FULL_TEAM, BALL, OPPONENTS, 2.0)
    assert warm[-1].mode is Mode.DEFEND
    marker = next(
        r.id for r in warm[-1].robots
        if r.command is Command.GOTO and _marks((r.target_x_m, r.target_y_m), OPPONENTS[1])
    )  # fmt: skip
    moved = tuple(HomeRobot(r.id, r.target_x_m, r.target_y_m, 0.0, r.role) for r in warm[-1].robots)
    # It dies where it stands, short of its mark: it is told to move and does not.
    moved = tuple(r if r.id != marker else HomeRobot(r.id, -0.9, 0.5, 0.0, r.role) for r in moved)
    planner.memory = planner.memory._replace(watches=None)
    plans = play(planner, moved, BALL, OPPONENTS, 6.0, dead={marker})
    frames_to_fail = next(
        i for i, p in enumerate(plans) if _health(p, marker) is RobotHealth.FAILED
    )
    assert (frames_to_fail + 1) * FRAME_NS <= FAIL_NS + 2 * FRAME_NS
    assert _health(plans[frames_to_fail - 10], marker) is RobotHealth.SUSPECT
    # Marked again by another robot within a second of the failure being found.
    marked_at = next(
        i for i, p in enumerate(plans)
        if i > frames_to_fail and any(
            r.id != marker and r.command is Command.GOTO
            and _marks((r.target_x_m, r.target_y_m), OPPONENTS[1]) for r in p.robots
        )
    )  # fmt: skip
    assert (marked_at - frames_to_fail) * FRAME_NS <= 1_000_000_000
    # And the dead robot is in no field: its region no longer "marks" for the others.
    last = plans[-1]
    assert last.for_robot(marker).health is RobotHealth.FAILED


def test_without_reallocation_the_failure_is_reported_but_nothing_changes():
    planner = Planner(OFF)
    home = FULL_TEAM
    plans = play(planner, home, BALL, OPPONENTS, 5.0, dead={1})
    assert plans[-1].for_robot(1).health is RobotHealth.FAILED
    assert all(p.for_robot(1).role is Role.DEFENDER for p in plans)
    assert {r.role for r in plans[-1].robots} == set(Role)


@pytest.mark.parametrize("use_fast", [True, False])
def test_a_missing_goalie_is_replaced_by_the_robot_nearest_the_goal(use_fast):
    home = tuple(r for r in FULL_TEAM if r.role is not Role.GOALIE)
    plan = Planner(use_fast=use_fast).step(WorldState(Ball(0.3, 0.0), home, (Opponent(0.6, 0.1),)))
    goalies = [r.id for r in plan.robots if r.role is Role.GOALIE]
    assert goalies == [1]  # the defender, nearest our goal
    assert plan.for_robot(1).target_x_m < -1.2
    off = Planner(OFF).step(WorldState(Ball(0.3, 0.0), home, (Opponent(0.6, 0.1),)))
    assert all(r.role is not Role.GOALIE for r in off.robots)


def test_a_dead_goalie_is_replaced():
    plans = play(Planner(), FULL_TEAM, (-0.2, 0.5), ((0.3, 0.3),), 5.0, dead={0})
    assert plans[-1].for_robot(0).health is RobotHealth.FAILED
    keeper = [
        r for r in plans[-1].robots if r.role is Role.GOALIE and r.health is not RobotHealth.FAILED
    ]
    assert len(keeper) == 1 and keeper[0].id != 0
    assert keeper[0].target_x_m < -1.1  # and it goes in goal


def test_roles_do_not_flicker_over_a_sequence():
    plans = play(Planner(), FULL_TEAM, BALL, OPPONENTS, 6.0)
    roles = [tuple(r.role for r in p.robots) for p in plans]
    assert all(r == roles[0] for r in roles)
    assert roles[0] == tuple(r.role for r in FULL_TEAM)
    # With a failure, the roles change once, then hold.
    plans = play(Planner(), FULL_TEAM, BALL, OPPONENTS, 8.0, dead={3})
    changes = sum(
        1 for a, b in itertools.pairwise(plans)
        if tuple(r.role for r in a.robots) != tuple(r.role for r in b.robots)
    )  # fmt: skip
    assert changes <= 1


def test_a_wedged_kicker_loses_the_ball_to_the_next_robot():
    # The kicker cannot close on the ball (wedged): it is judged ineffective, and the next
    # robot takes the ball for the cooldown (paper 4.1: "the system would not reallocate").
    planner = Planner()
    plans = play(planner, FULL_TEAM, (0.3, 0.0), ((0.8, 0.1),), 6.0, stuck_kicker=True)
    first = plans[0].kicker
    doubted = next(
        i for i, p in enumerate(plans)
        if p.for_robot(first).health in (RobotHealth.KICK_INEFFECTIVE, RobotHealth.SUSPECT)
    )  # fmt: skip
    assert doubted * FRAME_NS <= max(KICK_NS, SUSPECT_NS) + FRAME_NS
    assert any(p.kicker not in (None, first) for p in plans[doubted:])
    off = play(Planner(OFF), FULL_TEAM, (0.3, 0.0), ((0.8, 0.1),), 6.0, stuck_kicker=True)
    assert all(p.kicker == first for p in off)


def test_a_robot_held_against_another_is_locked_not_failed():
    home = _team((0, -1.25, 0.0, Role.GOALIE), (1, -0.4, 0.0, Role.DEFENDER))
    # An opponent leaning on the defender; the defender is told to go somewhere and cannot.
    plans = play(Planner(), home, (0.6, 0.0), ((-0.28, 0.0),), 5.0, dead={1})
    assert plans[-1].for_robot(1).health is RobotHealth.LOCKED

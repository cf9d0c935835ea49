"""The health monitor: is each robot doing what it was told? (paper §4.1: "some form of
identification of lack of performance of individual robots before re-allocation").

After TIGERs' rule (a robot whose goal is more than 10 cm away and that has not moved 10 cm in
a while, while not blocked), judged per robot from what the camera sees and what the last plan
asked, with time taken from the world's ``t_ns``. Pure: the watch of every robot goes in with
the world and comes out updated. docs/planner.md, "RobotHealth and reallocation", gives the
thresholds and why.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import NamedTuple

from server.world import Command, Plan, RobotHealth, RobotPlan, WorldState

PROGRESS_M = 0.10
"""Moving this far from where the robot was last seen making progress counts as progress."""
GOAL_M = 0.10
"""A robot within this of its target has nothing to make progress on."""
SUSPECT_NS = 1_000_000_000
"""No progress for this long: suspect."""
FAIL_NS = 3_000_000_000
"""No progress for this long: locked when in contact, failed when free."""
UNSEEN_NS = 500_000_000
"""Unseen (tracked on memory) for longer than this: failed."""
KICK_NS = 3_000_000_000
"""A kicker that has not come ``KICK_CLOSE_M`` nearer the ball in this long: kick ineffective."""
KICK_CLOSE_M = 0.05
COOLDOWN_NS = 2_000_000_000
"""After any bad state, at least suspect for this long (hysteresis: no flicker back to ok)."""
CONTACT_M = 0.18
"""Centre to centre: a robot this near another one (ours or theirs) is in contact."""
WALL_M = 0.10
"""Centre to wall: a robot this near a wall is in contact with it."""
GAP_NS = 500_000_000
"""Frames further apart than this (a restart's hold, a paused match): the time between them is
not played, so every watch's clocks move on by it (a robot is not stalling while held, and a
dead robot's stall is not forgotten at each kick-off when goals come faster than ``FAIL_NS``)."""
TELEPORT_M = 0.30
"""A robot that moved this far between two frames was placed by hand (a restart): start anew."""

BAD = (RobotHealth.LOCKED, RobotHealth.FAILED, RobotHealth.KICK_INEFFECTIVE)


class Watch(NamedTuple):
    """What the monitor remembers of one robot."""

    health: RobotHealth
    anchor_x_m: float
    anchor_y_m: float
    anchor_t_ns: int
    last_x_m: float
    last_y_m: float
    kick_since_ns: int = -1
    """When it became kicker, or last closed on the ball (-1: not the kicker)."""
    kick_best_m: float = math.inf
    cooldown_until_ns: int = -1


Watches = Mapping[int, Watch]


def _fresh(x_m: float, y_m: float, t_ns: int) -> Watch:
    return Watch(RobotHealth.OK, x_m, y_m, t_ns, x_m, y_m)


def monitor(
    world: WorldState,
    watches: Watches,
    last_t_ns: int | None,
    last_plan: Mapping[int, RobotPlan],
) -> dict[int, Watch]:
    """Every home robot's watch after this frame, given the previous frame's watches, its time
    and what the previous plan told each robot."""
    t_ns = world.t_ns
    restart = last_t_ns is None or t_ns < last_t_ns
    watches = held_over(watches, 0 if last_t_ns is None else t_ns - last_t_ns)
    out: dict[int, Watch] = {}
    ball = world.ball
    hypot = math.hypot  # the same float as math.dist, without building tuples (a hot loop)
    for robot in world.home:
        x, y = robot.x_m, robot.y_m
        before = watches.get(robot.id)
        jumped = before is not None and (
            hypot(x - before.last_x_m, y - before.last_y_m) > TELEPORT_M
        )
        if before is None or restart or jumped:
            out[robot.id] = _fresh(x, y, t_ns)
            continue
        told = last_plan.get(robot.id)
        command = None if told is None else told.command
        bx, by, at = before.anchor_x_m, before.anchor_y_m, before.anchor_t_ns
        moved = hypot(x - bx, y - by) >= PROGRESS_M
        ax, ay = bx, by
        if command is None or command is Command.HALT:
            ax, ay, at = x, y, t_ns  # no goal: nothing to make progress on
        else:
            if command is Command.KICK:
                goal = None if ball is None else (ball.x_m, ball.y_m)
            else:
                goal = (told.target_x_m, told.target_y_m)  # type: ignore[union-attr]
            if goal is None or hypot(x - goal[0], y - goal[1]) <= GOAL_M or moved:
                ax, ay, at = x, y, t_ns
        stalled_ns = t_ns - at
        health: RobotHealth
        if before.health in (RobotHealth.FAILED, RobotHealth.LOCKED) and not moved:
            # Sticky until it is seen to move: a failed robot sent to its post may be given no
            # goal at all, and standing still then proves nothing.
            ax, ay, at = bx, by, before.anchor_t_ns
            health = before.health
        elif robot.age_ns > UNSEEN_NS:
            health = RobotHealth.FAILED
        elif stalled_ns >= FAIL_NS:
            health = (
                RobotHealth.LOCKED if _in_contact(world, robot.id, x, y) else RobotHealth.FAILED
            )
        elif stalled_ns >= SUSPECT_NS:
            health = RobotHealth.SUSPECT
        else:
            health = RobotHealth.OK
        kick_since, kick_best = -1, math.inf
        if command is Command.KICK and ball is not None:
            # Kept in the watch and compared with the fast path's: sqrt is rounded the same
            # in Python and numba, hypot is not (they differ in the last bit now and then).
            dx, dy = x - ball.x_m, y - ball.y_m
            distance = math.sqrt(dx * dx + dy * dy)
            kick_since, kick_best = before.kick_since_ns, before.kick_best_m
            if kick_since < 0 or distance < kick_best - KICK_CLOSE_M:
                kick_since, kick_best = t_ns, distance
            if t_ns - kick_since >= KICK_NS and health in (RobotHealth.OK, RobotHealth.SUSPECT):
                health = RobotHealth.KICK_INEFFECTIVE
        cooldown = before.cooldown_until_ns
        if health in BAD:
            cooldown = t_ns + COOLDOWN_NS
        elif health is RobotHealth.OK and t_ns < cooldown:
            health = RobotHealth.SUSPECT
        out[robot.id] = Watch(health, ax, ay, at, x, y, kick_since, kick_best, cooldown)
    return out


def held_over(watches: Watches, gap_ns: int) -> Watches:
    """The watches with their clocks moved on by a gap of more than ``GAP_NS`` between two
    frames (unplayed time); unchanged for a shorter one."""
    if gap_ns <= GAP_NS:
        return watches
    return {
        i: w._replace(
            anchor_t_ns=w.anchor_t_ns + gap_ns,
            kick_since_ns=w.kick_since_ns + gap_ns if w.kick_since_ns >= 0 else -1,
            cooldown_until_ns=w.cooldown_until_ns + gap_ns if w.cooldown_until_ns >= 0 else -1,
        )
        for i, w in watches.items()
    }


def _in_contact(world: WorldState, robot_id: int, x_m: float, y_m: float) -> bool:
    spec = world.field
    if spec.half_length_m - abs(x_m) < WALL_M or spec.half_width_m - abs(y_m) < WALL_M:
        return True
    others = [(r.x_m, r.y_m) for r in world.home if r.id != robot_id]
    others += [(o.x_m, o.y_m) for o in world.opponents]
    return any(math.dist((x_m, y_m), other) < CONTACT_M for other in others)


def health_events(before: Plan | None, after: Plan) -> list[tuple[str, str]]:
    """What changed in the team's health and roles between two plans, as (kind, detail) events
    for the stream and the recording's ``/events`` (so a replay can jump to them): a robot going
    bad (``health``: locked, failed, kick ineffective), one coming back from it (``recovered``),
    and the roles given anew (``reallocation``). ``suspect`` alone comes and goes with a
    contested ball and is not an event."""
    events: list[tuple[str, str]] = []
    was = {} if before is None else {r.id: r for r in before.robots}
    moved = []
    for robot in after.robots:
        old = was.get(robot.id)
        old_health = RobotHealth.OK if old is None else old.health
        if robot.health in BAD and robot.health is not old_health:
            events.append(("health", f"robot {robot.id} ({robot.role}): {robot.health}"))
        elif old_health in BAD and robot.health not in BAD:
            events.append(("recovered", f"robot {robot.id} ({robot.role}): {old_health} -> "
                                        f"{robot.health}"))  # fmt: skip
        if old is not None and old.role is not robot.role:
            moved.append(f"robot {robot.id} {old.role} -> {robot.role}")
    if moved:
        events.append(("reallocation", ", ".join(moved)))
    return events

"""Robot failures injected into a headless session (``match --fail ROLE@SECONDS[,...]``), and
how long the failed robot's task stays uncovered (docs/experiments.md, "Failures").

A failure is the simulator's own (``Match.failed``): the robot stops obeying and stands still,
as the dead robot of the '98 final did (paper §4.1). ``ROLE`` names the robot by its starting
role, or ``kicker`` for whichever robot the plan has kicking at that moment; with
``in_defence`` the failure waits, from its time on, for the first plan in defence.

The failed robot's task is covered again at the first frame in which a live robot holds it in the
plan and stands at it: the failed robot's role and within ``COVER_M`` of that role's target, or
(a failed kicker) the plan's kicker and within ``COVER_M`` of the ball. The same rule for MAPS
with and without reallocation; without it a role never passes to another robot, so only a kick
can be covered (by another robot becoming the nearest to the ball).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from server.sim.engine import ROLES, Match
from server.world import Command, Mode, Role

COVER_M = 0.30
"""A live robot this near the task's point covers it (two robot widths)."""
KICKER = "kicker"
NAMES: tuple[str, ...] = (*(role.value for role in Role), KICKER)


@dataclass(frozen=True, slots=True)
class Failure:
    role: str
    at_s: float
    in_defence: bool = False

    def __post_init__(self) -> None:
        if self.role not in NAMES:
            raise ValueError(f"unknown robot {self.role!r} to fail; choose from {list(NAMES)}")
        if not (math.isfinite(self.at_s) and self.at_s >= 0):
            raise ValueError(f"failure time must be a finite number of seconds >= 0: {self.at_s}")


def parse_failures(text: str) -> tuple[Failure, ...]:
    """``defender@30,kicker@45.5`` -> failures; a ValueError names the bad part."""
    failures = []
    for part in text.split(","):
        role, _, at = part.strip().partition("@")
        if not role or not at:
            raise ValueError(f"--fail: expected ROLE@SECONDS, got {part.strip()!r}")
        try:
            seconds = float(at)
        except ValueError:
            raise ValueError(f"--fail: {at!r} is not a number of seconds") from None
        failures.append(Failure(role, seconds))
    return tuple(failures)


@dataclass
class _Pending:
    failure: Failure
    robot: int = -1
    failed_at_s: float = -1.0
    covered_at_s: float = -1.0


def run_with_failures(
    match: Match, failures: tuple[Failure, ...], until_s: float
) -> list[tuple[float, bool]]:
    """Play to ``until_s`` of running clock, injecting the failures; for each failure that
    happened, the seconds until its task was covered again (censored at the session's end when
    it never was) and whether it was. Failures that never came (no defence after their time)
    are left out."""
    pending = [_Pending(f) for f in failures]
    frames = match.frames_seen
    while match.referee.clock_s < until_s - 1e-9:
        match.step()
        if match.frames_seen == frames or match.last_plan is None:
            continue
        frames = match.frames_seen
        now_s = match.referee.clock_s
        for p in pending:
            if p.robot < 0 and now_s >= p.failure.at_s:
                _maybe_fail(match, p, now_s)
            elif p.robot >= 0 and p.covered_at_s < 0 and _covered(match, p):
                p.covered_at_s = now_s
    end_s = match.referee.clock_s
    return [
        ((p.covered_at_s if p.covered_at_s >= 0 else end_s) - p.failed_at_s, p.covered_at_s >= 0)
        for p in pending
        if p.robot >= 0
    ]


def _maybe_fail(match: Match, p: _Pending, now_s: float) -> None:
    plan = match.last_plan
    assert plan is not None
    if p.failure.in_defence and plan.mode is not Mode.DEFEND:
        return
    if p.failure.role == KICKER:
        if plan.kicker is None or plan.kicker in match.failed:
            return
        robot = plan.kicker
    else:
        robot = ROLES.index(Role(p.failure.role))
        if robot in match.failed:
            return
    match.failed.add(robot)
    p.robot, p.failed_at_s = robot, now_s


def _covered(match: Match, p: _Pending) -> bool:
    """A live robot has the failed robot's task in the plan and stands at it: the failed
    role's holder within ``COVER_M`` of its target, or a live kicker within it of the ball."""
    plan = match.last_plan
    assert plan is not None
    bx, by, _, _ = match.physics.ball_state()
    for robot in plan.robots:
        if robot.id in match.failed:
            continue
        if p.failure.role == KICKER:
            if robot.id != plan.kicker:
                continue
            point = (bx, by)
        else:
            if robot.role is not ROLES[p.robot]:
                continue
            point = (
                (bx, by) if robot.command is Command.KICK else (robot.target_x_m, robot.target_y_m)
            )
        pose = match.physics.home_pose(robot.id)
        if math.dist((pose.x_m, pose.y_m), point) < COVER_M:
            return True
    return False

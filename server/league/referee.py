"""The game controller's referee messages to what the console does (docs/league.md).

Each command puts the team under one of three gates:

- ``halt``: HALT and both teams' timeouts. Every robot stops at once (HALT_ALL on the radio).
- ``stop``: STOP, ball placement, and every restart until it is ours to take (the other team's
  kick-offs, penalties and free kicks; our own kick-off and penalty until NORMAL_START). The
  planner goes on, but no robot kicks and every target is kept ``STOP_CLEARANCE_M`` from the ball
  (the rules' 0.5 m, with a margin).
- ``play``: NORMAL_START, FORCE_START and our own direct free kick: MAPS plays.

A state change (stage, command, sides, goalkeeper, score) is a recording event, so replay can
jump to it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

from server.league.proto.ssl_gc_game_event_pb2 import GameEvent
from server.league.proto.ssl_gc_referee_message_pb2 import Referee
from server.league.view import MM_PER_M, LeagueView, TeamColour
from server.world import Command, Plan, RobotPlan, WorldState

STOP_CLEARANCE_M = 0.55


class Gate(StrEnum):
    HALT = "halt"
    STOP = "stop"
    PLAY = "play"


_HALT = {"HALT", "TIMEOUT_YELLOW", "TIMEOUT_BLUE"}
_PLAY = {"NORMAL_START", "FORCE_START"}
_OURS_TO_TAKE = ("DIRECT_FREE_", "INDIRECT_FREE_")


def gate_for(command: str, colour: TeamColour) -> Gate:
    """The gate a referee command puts ``colour`` under."""
    if command in _HALT:
        return Gate.HALT
    if command in _PLAY:
        return Gate.PLAY
    ours = command.endswith("_" + colour.name)
    if ours and command.startswith(_OURS_TO_TAKE):
        return Gate.PLAY
    return Gate.STOP


@dataclass(frozen=True, slots=True)
class RefereeState:
    stage: str
    command: str
    command_counter: int
    gate: Gate
    blue_on_positive_half: bool | None
    our_goalie: int | None
    score_for: int
    score_against: int
    next_command: str | None = None
    designated_m: tuple[float, float] | None = None
    """The ball placement target, our frame."""
    game_events: tuple[str, ...] = ()

    def summary(self) -> str:
        return f"{self.command} ({self.stage})"


def referee_state(msg: Referee, colour: TeamColour) -> RefereeState:
    """What a referee message says to ``colour`` (positions in our frame, given its sides)."""
    ours, theirs = (msg.yellow, msg.blue) if colour is TeamColour.YELLOW else (msg.blue, msg.yellow)
    side = msg.blue_team_on_positive_half if msg.HasField("blue_team_on_positive_half") else None
    command = Referee.Command.Name(msg.command)
    designated = None
    if msg.HasField("designated_position"):
        view = LeagueView.for_side(colour, side)
        p = msg.designated_position
        designated = view.to_ours(p.x / MM_PER_M, p.y / MM_PER_M)
    return RefereeState(
        stage=Referee.Stage.Name(msg.stage),
        command=command,
        command_counter=msg.command_counter,
        gate=gate_for(command, colour),
        blue_on_positive_half=side,
        our_goalie=ours.goalkeeper,
        score_for=ours.score,
        score_against=theirs.score,
        next_command=(
            Referee.Command.Name(msg.next_command) if msg.HasField("next_command") else None
        ),
        designated_m=designated,
        game_events=tuple(
            GameEvent.Type.Name(e.type) if e.type in GameEvent.Type.values() else str(e.type)
            for e in msg.game_events
        ),
    )


def changes(old: RefereeState | None, new: RefereeState) -> list[tuple[str, str]]:
    """Recording events (kind, detail) for what changed from ``old`` to ``new``."""
    events: list[tuple[str, str]] = []
    if old is None or (old.command, old.command_counter) != (new.command, new.command_counter):
        events.append(("referee", f"{new.command}: {new.gate} ({new.stage})"))
    elif old.stage != new.stage:
        events.append(("referee", f"stage {new.stage}"))
    if old is not None and (old.score_for, old.score_against) != (
        new.score_for,
        new.score_against,
    ):
        events.append(("referee", f"score {new.score_for}:{new.score_against}"))
    side = new.blue_on_positive_half
    if side is not None and (old is None or old.blue_on_positive_half != side):
        events.append(("referee", f"blue defends the {'positive' if side else 'negative'} half"))
    fresh = set(new.game_events) - set(() if old is None else old.game_events)
    events.extend(("referee", f"game event {name}") for name in sorted(fresh))
    return events


def _clear_of_ball(
    x: float, y: float, bx: float, by: float, clearance: float
) -> tuple[float, float]:
    dx, dy = x - bx, y - by
    d = math.hypot(dx, dy)
    if d >= clearance:
        return x, y
    if d < 1e-9:  # on the ball: step back towards our own goal
        return bx - clearance, by
    return bx + dx * clearance / d, by + dy * clearance / d


def restrain(plan: Plan, world: WorldState, gate: Gate) -> Plan:
    """The plan as the gate allows it: unchanged in play, every robot halted under HALT, and
    under STOP no kicks and no target closer to the ball than ``STOP_CLEARANCE_M``."""
    if gate is Gate.PLAY:
        return plan
    robots = []
    for r in plan.robots:
        if gate is Gate.HALT:
            home = world.robot(r.id)
            x, y = (home.x_m, home.y_m) if home is not None else (r.target_x_m, r.target_y_m)
            robots.append(RobotPlan(r.id, r.role, Command.HALT, x, y))
        elif world.ball is None or r.command is Command.HALT:
            robots.append(r._replace(command=Command.GOTO) if r.command is Command.KICK else r)
        else:
            if r.command is Command.KICK:  # stand off on the line the kick would take
                home = world.robot(r.id)
                tx, ty = (home.x_m, home.y_m) if home is not None else (r.target_x_m, r.target_y_m)
            else:
                tx, ty = r.target_x_m, r.target_y_m
            x, y = _clear_of_ball(tx, ty, world.ball.x_m, world.ball.y_m, STOP_CLEARANCE_M)
            robots.append(RobotPlan(r.id, r.role, Command.GOTO, x, y))
    note = f"referee: {gate}"
    return plan._replace(robots=tuple(robots), kicker=None, notes=(*plan.notes, note))

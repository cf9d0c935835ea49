"""World and plan values shared by vision, the planner, the radio and the simulator.

A ``WorldState`` is what the overhead camera saw (after tracking); a ``Plan`` is what MAPS tells
each robot. Both are immutable: stages hand new values on, never mutate old ones. Frames and units
follow docs/conventions.md (metres, radians, field frame with +x to the opponent goal).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from typing import NamedTuple

from server.field import DEFAULT_FIELD, FieldSpec


class Role(StrEnum):
    """A home robot's field position (the paper's "robot's position")."""

    GOALIE = "goalie"
    DEFENDER = "defender"
    LEFT_WING = "left_wing"
    RIGHT_WING = "right_wing"
    CENTRE = "centre"


class Command(StrEnum):
    """The paper's three robot commands (radio frame v1 cmd 0, 1, 2)."""

    HALT = "halt"
    GOTO = "goto"
    KICK = "kick"


class Mode(StrEnum):
    ATTACK = "attack"
    DEFEND = "defend"


class RobotHealth(StrEnum):
    """A robot's health as the planner's monitor judges it (``server.maps.health``)."""

    OK = "ok"
    SUSPECT = "suspect"
    """No progress towards its target for a while; penalised as kicker."""
    LOCKED = "locked"
    """No progress while in contact with another robot or a wall (it usually passes)."""
    FAILED = "failed"
    """No progress while free, or unseen past a limit: it leaves every field."""
    KICK_INEFFECTIVE = "kick_ineffective"
    """A kicker that has not closed on the ball for a while."""


def _check_finite(owner: str, **values: float) -> None:
    for name, value in values.items():
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{owner}.{name} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise ValueError(f"{owner}.{name} must be finite, got {value!r}")


@dataclass(frozen=True, slots=True)
class Ball:
    x_m: float
    y_m: float
    vx_mps: float = 0.0
    vy_mps: float = 0.0
    age_ns: int = 0
    """Time since the ball was last seen; 0 when seen in this frame."""

    def __post_init__(self) -> None:
        _check_finite("ball", x=self.x_m, y=self.y_m, vx=self.vx_mps, vy=self.vy_mps)


@dataclass(frozen=True, slots=True)
class HomeRobot:
    id: int
    x_m: float
    y_m: float
    theta_rad: float
    role: Role
    vx_mps: float = 0.0
    vy_mps: float = 0.0
    age_ns: int = 0
    """Time since the robot was last seen; 0 when seen in this frame."""

    def __post_init__(self) -> None:
        if isinstance(self.id, bool) or not isinstance(self.id, int) or not 0 <= self.id <= 255:
            raise ValueError(f"robot id must be an integer in [0, 255], got {self.id!r}")
        _check_finite(
            f"robot {self.id}",
            x=self.x_m,
            y=self.y_m,
            theta=self.theta_rad,
            vx=self.vx_mps,
            vy=self.vy_mps,
        )
        if not isinstance(self.role, Role):
            raise ValueError(f"robot {self.id}: role must be a Role, got {self.role!r}")


@dataclass(frozen=True, slots=True)
class Opponent:
    x_m: float
    y_m: float
    vx_mps: float = 0.0
    vy_mps: float = 0.0
    age_ns: int = 0

    def __post_init__(self) -> None:
        _check_finite("opponent", x=self.x_m, y=self.y_m, vx=self.vx_mps, vy=self.vy_mps)


MAX_PER_SIDE = 255
"""Home robots, and opponents, a world may hold: a radio frame carries at most 255 of each."""


@dataclass(frozen=True, slots=True)
class WorldState:
    """Everything the planner knows at one instant."""

    ball: Ball | None
    home: tuple[HomeRobot, ...]
    opponents: tuple[Opponent, ...] = ()
    field: FieldSpec = DEFAULT_FIELD
    t_ns: int = 0

    def __post_init__(self) -> None:
        if len(self.home) > MAX_PER_SIDE or len(self.opponents) > MAX_PER_SIDE:
            raise ValueError(f"a world holds at most {MAX_PER_SIDE} robots and opponents")
        ids = [robot.id for robot in self.home]
        if len(set(ids)) != len(ids):
            raise ValueError(f"home robot ids must be unique, got {ids}")
        goalies = [robot.id for robot in self.home if robot.role is Role.GOALIE]
        if len(goalies) > 1:
            raise ValueError(f"at most one goalie, got robots {goalies}")

    def robot(self, robot_id: int) -> HomeRobot | None:
        return next((robot for robot in self.home if robot.id == robot_id), None)


class RobotPlan(NamedTuple):
    """One robot's command. For ``halt`` the target is where the robot stands.

    Immutable like the other values, but a NamedTuple rather than a frozen dataclass: the planner
    builds one per robot every frame, and a NamedTuple is about three times cheaper to build."""

    id: int
    role: Role
    command: Command
    target_x_m: float
    target_y_m: float
    health: RobotHealth = RobotHealth.OK


class Plan(NamedTuple):
    """The team's commands for one frame (a NamedTuple, like RobotPlan: built every frame)."""

    mode: Mode
    kicker: int | None
    robots: tuple[RobotPlan, ...]
    elapsed_us: float = 0.0
    notes: tuple[str, ...] = ()
    """Why the plan is degraded, if it is ("ball unseen: holding formation")."""

    def for_robot(self, robot_id: int) -> RobotPlan | None:
        return next((robot for robot in self.robots if robot.id == robot_id), None)

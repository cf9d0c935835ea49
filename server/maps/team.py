"""Algorithm 1's "go to" targets, handed out in turn (docs/planner.md, "One point, one robot").

The paper builds each robot's "go to" field from where the other robots stand. We hand the
targets out one robot at a time, in world order, after the goalie's and the kicker's: a robot
already handed a target counts at that target (its personal region in attack, its large negative
region in defence; the kicker at the ball), and a cell whose target lies within
``target_spacing_m`` of a target already handed out is not chosen. So no two robots are sent to
one point, and a robot that marks an opponent leaves the next robot to mark another.
"""

from __future__ import annotations

from server.maps.fields import WorkingField, attack_goto_field, cell_target, defend_goto_field
from server.maps.params import Params
from server.world import Command, Mode, RobotPlan, Role, WorldState

Point = tuple[float, float]


def first_placed(ball: Point, goalie: RobotPlan | None, kicker: int | None) -> dict[int, Point]:
    """Where the goalie and the kicker will be: the goalie at its target (at the ball when it
    clears), the kicker at the ball."""
    placed: dict[int, Point] = {}
    if goalie is not None:
        clears = goalie.command is Command.KICK
        placed[goalie.id] = ball if clears else (goalie.target_x_m, goalie.target_y_m)
    if kicker is not None:
        placed[kicker] = ball
    return placed


def support_targets(
    world: WorldState,
    ball: Point,
    params: Params,
    kicker: int | None,
    mode: Mode,
    placed: dict[int, Point],
) -> tuple[dict[int, Point], dict[int, WorkingField]]:
    """Every field robot's "go to" target but the kicker's, in world order, and its field."""
    placed = dict(placed)
    targets: dict[int, Point] = {}
    fields: dict[int, WorkingField] = {}
    for robot in world.home:
        if robot.role is Role.GOALIE or robot.id == kicker:
            continue
        taken = list(placed.values())
        if mode is Mode.ATTACK:
            field = attack_goto_field(world, ball, robot, params, placed, kicker, taken)
        else:
            field = defend_goto_field(world, robot, params, placed, taken)
        assert field.chosen is not None
        target = cell_target(world.field, field.chosen, params, mode)
        placed[robot.id] = targets[robot.id] = target
        fields[robot.id] = field
    return targets, fields

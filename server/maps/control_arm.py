"""The paper's control arm (§4.2, coordination off): no fields, no roles' jobs, every robot is
told to kick the ball at the opponents' goal mouth. The baseline the experiment measures MAPS
against, and the simulator's own planner when nothing else plans."""

from __future__ import annotations

from server.world import Command, Mode, Plan, RobotPlan, WorldState


def control_arm_plan(world: WorldState) -> Plan:
    """Every robot is told to kick the ball to the goal mouth."""
    gx, gy = world.field.opponent_goal_m
    robots = tuple(RobotPlan(r.id, r.role, Command.KICK, gx, gy) for r in world.home)
    return Plan(mode=Mode.ATTACK, kicker=None, robots=robots)

"""``maps-console bench plan``: a full MAPS plan per world, the numba fast path beside the numpy
reference in the same process, on 5v5 and 11v11 teams over 30x16, 120x64 and 300x160 grids.

Each case cycles through a fixed set of random worlds (seeded), each held for a few frames with
the robots drifting, so the ball, the kicker and the mode vary as in a match and the planner's
memory (hysteresis, the health monitor, reallocation: all on) is carried; the median is over
repeated batches. Times are the planning thread's CPU time (``time.thread_time``): a plan's cost,
which wall time on a shared machine overstates by the neighbours' share of the cores.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import replace
from typing import Any

import numpy as np

from server.benchmarks.harness import Case, median_us
from server.field import FieldSpec
from server.maps import fast
from server.maps.params import DEFAULT_PARAMS
from server.maps.planner import plan_step
from server.world import Ball, HomeRobot, Mode, Opponent, Role, WorldState

GRIDS = ((30, 16), (120, 64), (300, 160))
TEAMS = (5, 11)
TARGETS_US = {
    "plan 5v5 30x16 fast": 25.0,
    "plan 5v5 300x160 fast": 1500.0,
    "plan 5v5 30x16 reference": 300.0,
}
ROLES = (Role.DEFENDER, Role.LEFT_WING, Role.RIGHT_WING, Role.CENTRE)


def random_worlds(spec: FieldSpec, per_team: int, count: int, seed: int = 1998) -> list[WorldState]:
    rng = np.random.default_rng(seed)
    worlds = []
    for _ in range(count):

        def point() -> tuple[float, float]:
            return (
                float(rng.uniform(-spec.half_length_m + 0.1, spec.half_length_m - 0.1)),
                float(rng.uniform(-spec.half_width_m + 0.1, spec.half_width_m - 0.1)),
            )

        home = [HomeRobot(0, -spec.half_length_m + 0.1, 0.0, 0.0, Role.GOALIE)]
        home += [HomeRobot(i, *point(), 0.0, ROLES[i % 4]) for i in range(1, per_team)]
        opponents = tuple(Opponent(*point()) for _ in range(per_team))
        worlds.append(WorldState(Ball(*point()), tuple(home), opponents, spec))
    return worlds


FRAME_NS = 16_666_667


def sequence(worlds: list[WorldState], frames: int = 8) -> list[WorldState]:
    """Each world held for ``frames`` frames at 60 Hz, its home robots drifting 1 cm a frame,
    so the health monitor and reallocation see a match's steady state between the jumps."""
    out: list[WorldState] = []
    for world in worlds:
        for k in range(frames):
            home = tuple(replace(r, x_m=r.x_m + 0.01 * k) for r in world.home)
            out.append(replace(world, home=home, t_ns=len(out) * FRAME_NS))
    return out


def _plan_case(worlds: list[WorldState], use_fast: bool, min_time_s: float) -> float:
    """One plan per frame of the sequence, the planner's memory carried (monitor and
    reallocation on, as in a match)."""
    frames = sequence(worlds)
    state: dict[str, Any] = {"k": 0, "memory": None}

    def run() -> None:
        k = state["k"]
        if k == len(frames):
            k, state["memory"] = 0, None
        result = plan_step(frames[k], DEFAULT_PARAMS, state["memory"], use_fast=use_fast)
        state["k"], state["memory"] = k + 1, result.memory

    return median_us(run, min_time_s=min_time_s, clock=time.thread_time)


def _all_fields_us(worlds: list[WorldState], min_time_s: float) -> float:
    """Every working field for every field robot: kick-to, attack and defence go-to."""
    cycle = itertools.cycle(worlds)

    def run() -> None:
        world = next(cycle)
        assert world.ball is not None
        ball = (world.ball.x_m, world.ball.y_m)
        fast.plan_targets(world, ball, DEFAULT_PARAMS, 1, Mode.ATTACK)
        fast.plan_targets(world, ball, DEFAULT_PARAMS, None, Mode.DEFEND)

    return median_us(run, min_time_s=min_time_s, clock=time.thread_time)


def cases(quick: bool) -> list[Case]:
    min_time_s = 0.05 if quick else 0.4
    out: list[Case] = []
    for (nx, ny), per_team in itertools.product(GRIDS, TEAMS):
        spec = FieldSpec(nx=nx, ny=ny)
        worlds = random_worlds(spec, per_team, 16)
        size = f"{per_team}v{per_team} {nx}x{ny}"
        reference_us = _plan_case(worlds, False, min_time_s if nx < 300 else min_time_s / 2)
        fast_us = _plan_case(worlds, True, min_time_s)
        out.append(
            Case(
                f"plan {size} fast",
                fast_us,
                f"plan {size} reference",
                reference_us,
                TARGETS_US.get(f"plan {size} fast"),
            )
        )
        if (nx, per_team) == (30, 5):
            out.append(
                Case(
                    f"plan {size} reference",
                    reference_us,
                    f"plan {size} fast",
                    fast_us,
                    TARGETS_US[f"plan {size} reference"],
                )
            )
            out.append(
                Case(
                    f"all-fields {size} fast",
                    _all_fields_us(worlds, min_time_s),
                    f"plan {size} reference",
                    reference_us,
                    extra={"fields": "kick-to, attack and defend go-to for every field robot"},
                )
            )
    return out

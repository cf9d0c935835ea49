"""Simulator benchmarks: real-time factor of a 5v5 session, and the paper's full experiment.

The baseline of the real-time case is bare pymunk stepping of the same bodies in the same
process (the physics floor); its ratio says how much the firmware, planner and radio cost.
"""

from __future__ import annotations

import os
import time

from server.benchmarks.harness import Case
from server.sim.engine import Match
from server.sim.profile import PROFILES
from server.sim.session import SessionConfig, build_match, run_sessions, session_configs

REALTIME_TARGET = 150.0
"""5v5 against the blocks, either profile, one core (issue 15)."""
CHASER_TARGET = 100.0
EXPERIMENT_TARGET_S = 300.0


def _per_sim_second_us(match: Match, sim_s: float) -> float:
    start_clock = match.referee.clock_s
    start = time.perf_counter()
    match.run_until(start_clock + sim_s)
    return (time.perf_counter() - start) / sim_s * 1e6


def _bare_physics_us(match: Match, sim_s: float) -> float:
    """The same space stepped with nothing else, its robots driving circles into each other
    and the walls: the floor for one simulated second."""
    physics = match.physics
    steps = round(sim_s / physics.config.dt_s)
    for index in range(len(physics.home)):
        physics.drive_home(index, 0.6, 0.8)
    for index in range(len(physics.opponents)):
        physics.drive_opponent(index, 0.6, 0.8)
    start = time.perf_counter()
    for _ in range(steps):
        physics.step()
    return (time.perf_counter() - start) / sim_s * 1e6


def _realtime_case(
    name: str, config: SessionConfig, sim_s: float, target: float = REALTIME_TARGET
) -> Case:
    match = build_match(config)
    match.run_until(1.0)  # warm up: numba kernels, caches
    samples = [_per_sim_second_us(match, sim_s) for _ in range(3)]
    median = sorted(samples)[1]
    floor = _bare_physics_us(build_match(config), sim_s)
    return Case(
        name=name,
        median_us=median,
        baseline="bare pymunk stepping of the same bodies, per simulated second",
        baseline_median_us=floor,
        target_us=1e6 / target,
        extra={"realtime_factor": round(1e6 / median, 1), "unit": "per simulated second"},
    )


def _experiment_case() -> Case:
    workers = min(2, os.cpu_count() or 1)
    configs = []
    for profile in PROFILES.values():
        for coordination in (True, False):
            base = SessionConfig(coordination=coordination, minutes=5.0, seed=0, profile=profile)
            configs += session_configs(base, 30)
    start = time.perf_counter()
    run_sessions(configs, workers=workers)
    wall_s = time.perf_counter() - start
    sim_s = sum(c.minutes * 60.0 for c in configs)
    return Case(
        name="sim experiment 2 profiles x 2 arms x 30 sessions x 5 min",
        median_us=wall_s * 1e6,
        baseline="the simulated time itself (real time)",
        baseline_median_us=sim_s * 1e6,
        target_us=EXPERIMENT_TARGET_S * 1e6,
        extra={
            "workers": workers,
            "wall_s": round(wall_s, 1),
            "realtime_factor": round(sim_s / wall_s, 1),
        },
    )


def cases(quick: bool) -> list[Case]:
    sim_s = 5.0 if quick else 30.0
    out = []
    for name, profile in PROFILES.items():
        out += [
            _realtime_case(
                f"sim 5v5 truth realtime-factor {name} (MAPS vs blocks)",
                SessionConfig(coordination=True, opponents="stationary", profile=profile),
                sim_s,
            ),
            _realtime_case(
                f"sim 5v5 truth realtime-factor {name} (control arm vs blocks)",
                SessionConfig(coordination=False, opponents="stationary", profile=profile),
                sim_s,
            ),
            _realtime_case(
                f"sim 5v5 truth realtime-factor {name} (MAPS vs chaser team)",
                SessionConfig(coordination=True, opponents="chaser", profile=profile),
                sim_s,
                CHASER_TARGET,
            ),
        ]
    if not quick:
        out.append(_experiment_case())
    return out

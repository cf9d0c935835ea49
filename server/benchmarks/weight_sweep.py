"""Sweep each planner weight over its schema range and plot how far the targets move.

A weight is a cliff when a small change of it sends a robot far away: an operator tuning it live
cannot find a setting between the two. For every weight of the working fields (every other
weight at its default), this plans four worlds (an attack, a defence near the home goal, the
kicker beside the ball near the opponent goal, play by the left wall) at ``STEPS`` values across
the weight's range, and records each robot's target. It prints, per weight, the largest move of
any target between two neighbouring values, and writes the plot to docs/weight-sweep.png.

Run with ``python -m server.benchmarks.weight_sweep [--out PATH]``; docs/planner.md quotes the
result.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt

from server.maps.params import DEFAULT_PARAMS, PARAM_SPECS, ParamSpec
from server.maps.planner import plan_step
from server.world import Ball, HomeRobot, Opponent, Role, WorldState

STEPS = 61
GROUPS = ("base", "kick_to", "attack", "defend", "team")
CLIFF_M = 0.30
"""A move this large (about three cells) counts as a cliff."""
NEAR = 0.25
"""Near the default: within this fraction of the default either side of it (a quarter up or
down, the kind of change an operator tries first)."""
NEAR_STEPS = 21
ROLES = (Role.DEFENDER, Role.LEFT_WING, Role.RIGHT_WING, Role.CENTRE)
BLOCKS = ((1.22, 0.08), (0.90, 0.22), (0.90, -0.22), (0.35, 0.45), (0.35, -0.45))

Point = tuple[float, float]


def _world(ball: Point, field: list[Point], opponents: tuple[Point, ...]) -> WorldState:
    home = [HomeRobot(0, -1.25, 0.0, 0.0, Role.GOALIE)]
    home += [HomeRobot(i + 1, x, y, 0.0, ROLES[i]) for i, (x, y) in enumerate(field)]
    return WorldState(Ball(*ball), tuple(home), tuple(Opponent(x, y) for x, y in opponents))


WORLDS: dict[str, WorldState] = {
    "attack": _world(
        (0.0, 0.02),
        [(-0.7, 0.0), (0.1, 0.45), (0.1, -0.45), (0.05, 0.0)],
        ((0.7, 0.3), (0.8, -0.3), (1.1, 0.0), (0.4, 0.5)),
    ),
    "defence": _world(
        (-0.9, 0.1),
        [(-0.6, 0.0), (-0.4, 0.4), (-0.4, -0.4), (-0.2, 0.0)],
        ((-0.8, 0.15), (-0.7, -0.3), (-0.3, 0.3), (0.2, 0.0)),
    ),
    "kicker by the ball": _world(
        (1.2, 0.3), [(-0.5, 0.0), (0.5, 0.4), (0.5, -0.4), (1.08, 0.3)], BLOCKS
    ),
    "left wall": _world(
        (0.4, 0.72), [(-0.6, 0.0), (0.1, 0.5), (0.1, -0.5), (0.25, 0.68)], ((0.55, 0.7), (0.9, 0.2))
    ),
}


def targets(world: WorldState, changes: dict[str, float]) -> dict[int, Point]:
    params = DEFAULT_PARAMS.updated(changes)
    plan = plan_step(world, params).plan
    return {r.id: (r.target_x_m, r.target_y_m) for r in plan.robots}


def sweep(spec: ParamSpec) -> tuple[list[float], dict[str, list[float]], float, str, float]:
    """Values, per world the largest move from the default's targets at each value, the
    largest move between neighbouring values (with where it happened), and the largest move
    from the default's targets within ``NEAR`` of the default."""
    values = [spec.min + (spec.max - spec.min) * i / (STEPS - 1) for i in range(STEPS)]
    from_default: dict[str, list[float]] = {}
    worst, where = 0.0, ""
    reach = NEAR * abs(spec.default)
    near_values = [
        spec.default - reach + 2 * reach * i / (NEAR_STEPS - 1) for i in range(NEAR_STEPS)
    ]
    near_values = [min(max(v, spec.min), spec.max) for v in near_values]
    for name, world in WORLDS.items():
        default = targets(world, {})
        runs = [targets(world, {spec.name: v}) for v in values]
        from_default[name] = [max(math.dist(run[i], default[i]) for i in default) for run in runs]
        for k in range(1, STEPS):
            for i in default:
                jump = math.dist(runs[k][i], runs[k - 1][i])
                if jump > worst:
                    worst, where = jump, f"{name}, robot {i}, {values[k - 1]:g} to {values[k]:g}"
    near_move = 0.0
    for world in WORLDS.values():
        default = targets(world, {})
        for v in near_values:
            run = targets(world, {spec.name: v})
            near_move = max(near_move, *(math.dist(run[i], default[i]) for i in default))
    return values, from_default, worst, where, near_move


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/weight-sweep.png", help="where to write the plot")
    args = parser.parse_args()
    specs = [s for s in PARAM_SPECS if s.group in GROUPS]
    columns = 4
    rows = math.ceil(len(specs) / columns)
    figure, axes = plt.subplots(rows, columns, figsize=(4.0 * columns, 2.6 * rows), squeeze=False)
    print(
        "| weight | default | largest move within 25 % of the default (m) "
        "| largest step (m) | where |"
    )
    print("|---|---|---|---|---|")
    for n, spec in enumerate(specs):
        values, from_default, worst, where, near_move = sweep(spec)
        flag = " (cliff)" if near_move > CLIFF_M else ""
        print(
            f"| `{spec.name}` | {spec.default:g} | {near_move:.2f}{flag} | {worst:.2f} | {where} |"
        )
        ax = axes[n // columns][n % columns]
        for name, moves in from_default.items():
            ax.plot(values, moves, label=name, linewidth=1.2)
        ax.axvline(spec.default, color="black", linestyle="--", linewidth=0.8)
        ax.set_title(f"{spec.name} ({spec.unit or 'gain'})", fontsize=9)
        ax.set_ylim(0.0, 2.0)
        ax.tick_params(labelsize=7)
    for n in range(len(specs), rows * columns):
        axes[n // columns][n % columns].axis("off")
    axes[0][0].set_ylabel("largest target move\nfrom default (m)", fontsize=8)
    axes[0][0].legend(fontsize=7, loc="upper left")
    figure.suptitle(
        "Each weight swept over its range, the others at their defaults (dashed: the default)",
        fontsize=11,
    )
    figure.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.out, dpi=70)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

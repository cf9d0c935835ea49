"""``maps-console plan``: planning steps on world snapshots, as JSON.

``--world FILE.json`` plans one snapshot and prints one Plan. ``--worlds FILE.jsonl`` plans a
sequence, one snapshot a line (each with its ``t_ns``), and prints one Plan a line, the planner's
memory (hysteresis, the robots' health, their roles) carried from line to line.

One snapshot is planned by the numpy reference: loading numba and its cached kernels costs more
wall time than the reference's plan (docs/planner.md, "Speed"). A sequence is planned by the fast
path, warmed up first, so no plan's ``elapsed_us`` counts compilation or start-up.
"""

from __future__ import annotations

import argparse
import json

from server.errors import UserError
from server.maps.planner import PlannerMemory, plan_step, warm_up
from server.snapshot import SnapshotError, parse_world, plan_to_dict
from server.textfile import read_text_file


def add_arguments(parser: argparse.ArgumentParser) -> None:
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--world", metavar="FILE.json", help="one world snapshot ('-' for stdin)")
    source.add_argument(
        "--worlds",
        metavar="FILE.jsonl",
        help="a sequence of snapshots, one a line, each with t_ns ('-' for stdin)",
    )
    engine = parser.add_mutually_exclusive_group()
    engine.add_argument("--reference", action="store_true", help="plan with the numpy reference")
    engine.add_argument("--fast", action="store_true", help="plan with the numba fast path")
    parser.add_argument("--json", action="store_true", help="accepted for symmetry: output is JSON")


def run(args: argparse.Namespace) -> int:
    if args.world is not None:
        text = read_text_file(args.world)
        try:
            world, params = parse_world(text)
        except SnapshotError as error:
            raise UserError(f"{args.world}: {error}") from None
        use_fast = bool(args.fast)
        if use_fast:
            warm_up(params)
        result = plan_step(world, params, use_fast=use_fast)
        print(json.dumps(plan_to_dict(result.plan), indent=2))
        return 0
    return _run_sequence(args.worlds, use_fast=not args.reference)


def _run_sequence(path: str, *, use_fast: bool) -> int:
    lines = read_text_file(path).splitlines()
    parsed = []
    last_t_ns = -1
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            world, params = parse_world(line)
        except SnapshotError as error:
            raise UserError(f"{path}: line {number}: {error}") from None
        if "t_ns" not in json.loads(line):
            raise UserError(f"{path}: line {number}: missing 't_ns' (each line needs its time)")
        if world.t_ns < last_t_ns:
            raise UserError(f"{path}: line {number}: t_ns {world.t_ns} goes back in time")
        last_t_ns = world.t_ns
        parsed.append((world, params))
    if use_fast and parsed:
        warm_up(parsed[0][1])
    memory: PlannerMemory | None = None
    for world, params in parsed:
        result = plan_step(world, params, memory, use_fast=use_fast)
        memory = result.memory
        print(json.dumps({"t_ns": world.t_ns, **plan_to_dict(result.plan)}), flush=True)
    return 0

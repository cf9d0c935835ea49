"""``maps-console plan --world FILE.json``: one planning step on a world snapshot, as JSON."""

from __future__ import annotations

import argparse
import json

from server.errors import UserError
from server.maps.planner import plan_step
from server.snapshot import SnapshotError, parse_world, plan_to_dict
from server.textfile import read_text_file


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--world", required=True, metavar="FILE.json", help="world snapshot ('-' for stdin)"
    )
    parser.add_argument(
        "--reference", action="store_true", help="use the numpy reference instead of the fast path"
    )
    parser.add_argument("--json", action="store_true", help="accepted for symmetry: output is JSON")


def run(args: argparse.Namespace) -> int:
    text = read_text_file(args.world)
    try:
        world, params = parse_world(text)
    except SnapshotError as error:
        raise UserError(f"{args.world}: {error}") from None
    result = plan_step(world, params, use_fast=not args.reference)
    print(json.dumps(plan_to_dict(result.plan), indent=2))
    return 0

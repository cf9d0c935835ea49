"""``maps-console plan --world FILE.json``: one planning step on a world snapshot, as JSON."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from server.errors import UserError
from server.maps.planner import plan_step
from server.snapshot import SnapshotError, parse_world, plan_to_dict


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--world", required=True, metavar="FILE.json", help="world snapshot ('-' for stdin)"
    )
    parser.add_argument(
        "--reference", action="store_true", help="use the numpy reference instead of the fast path"
    )
    parser.add_argument("--json", action="store_true", help="accepted for symmetry: output is JSON")


def _read(path: str) -> str:
    if path == "-":
        return sys.stdin.read()
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UserError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise UserError(f"{path}: is a directory, not a world snapshot") from None
    except UnicodeDecodeError:
        raise UserError(f"{path}: not UTF-8 text") from None
    except OSError as error:
        raise UserError(f"{path}: {error.strerror}") from None


def run(args: argparse.Namespace) -> int:
    text = _read(args.world)
    try:
        world, params = parse_world(text)
    except SnapshotError as error:
        raise UserError(f"{args.world}: {error}") from None
    result = plan_step(world, params, use_fast=not args.reference)
    print(json.dumps(plan_to_dict(result.plan), indent=2))
    return 0

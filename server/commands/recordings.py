"""``maps-console recordings {list,info,recover}``: the match recordings on disk (DESIGN.md §7)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from server.errors import UserError
from server.recording.catalogue import RecordingError, RecordingInfo, info, list_recordings, recover


def add_arguments(parser: argparse.ArgumentParser) -> None:
    actions = parser.add_subparsers(dest="action", required=True, parser_class=type(parser))
    listing = actions.add_parser("list", help="every recording in a folder")
    listing.add_argument("directory", nargs="?", default="recordings", help="(default recordings)")
    listing.add_argument("--json", action="store_true", help="print JSON instead of a table")
    one = actions.add_parser("info", help="messages per topic, time span and metadata of one")
    one.add_argument("path", help="a .mcap or .mcap.part file")
    one.add_argument("--json", action="store_true", help="print JSON")
    fix = actions.add_parser(
        "recover", help="finish what a crash left: a .part file to a complete .mcap"
    )
    fix.add_argument("path", help="the .mcap.part file (it is kept as it is)")
    fix.add_argument("--output", help="where to write (default: the name without .part)")
    fix.add_argument("--json", action="store_true", help="print JSON")


def _line(rec: RecordingInfo) -> str:
    if rec.problem and not rec.messages:
        return f"{rec.path.name}  unreadable: {rec.problem}"
    line = (
        f"{rec.path.name}  {rec.status}  {rec.duration_s:8.1f} s  {rec.messages:8d} messages  "
        f"{rec.size_bytes / 1e6:7.2f} MB"
    )
    return line if rec.newer_version is None else f"{line}  ({rec.newer_version})"


def run(args: argparse.Namespace) -> int:
    try:
        if args.action == "list":
            found = list_recordings(Path(args.directory))
            if args.json:
                print(json.dumps({"recordings": [r.as_dict() for r in found]}, indent=2))
            else:
                print("\n".join(_line(r) for r in found) or f"no recordings in {args.directory}")
        elif args.action == "info":
            rec = info(Path(args.path))
            if args.json:
                print(json.dumps(rec.as_dict(), indent=2))
            else:
                print(_line(rec))
                for topic, count in sorted(rec.topics.items()):
                    print(f"  {topic:20s} {count:8d}")
                if rec.problem:
                    print(f"  note: {rec.problem}")
        else:
            rec = recover(Path(args.path), None if args.output is None else Path(args.output))
            if args.json:
                print(json.dumps(rec.as_dict(), indent=2))
            else:
                print(f"recovered {rec.messages} messages ({rec.duration_s:.1f} s) into {rec.path}")
    except RecordingError as error:
        raise UserError(str(error)) from None
    return 0

"""``maps-console recordings {list,info,recover,whatif}``: the match recordings on disk
(DESIGN.md §7), and the A/B of two weight sets re-planning one of them."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from server.console.presets import PresetError, PresetStore
from server.errors import UserError
from server.maps.params import DEFAULT_PARAMS
from server.recording import whatif
from server.recording.catalogue import RecordingError, RecordingInfo, info, list_recordings, recover
from server.recording.reader import RecordingReader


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
    ab = actions.add_parser(
        "whatif", help="A/B two weight sets: re-plan a recording with each, count the differences"
    )
    ab.add_argument("path", help="a .mcap file")
    ab.add_argument("--preset", required=True, help="B: a saved preset (a tune's best, say)")
    ab.add_argument(
        "--against",
        default="defaults",
        help="A: 'defaults', 'recorded' (the weights the match was played with) or a preset "
        "(default defaults)",
    )
    ab.add_argument("--presets", type=Path, default=Path("presets"), help="the preset folder")
    ab.add_argument("--json", action="store_true", help="print JSON")


def _line(rec: RecordingInfo) -> str:
    if rec.problem and not rec.messages:
        return f"{rec.path.name}  unreadable: {rec.problem}"
    line = (
        f"{rec.path.name}  {rec.status}  {rec.duration_s:8.1f} s  {rec.messages:8d} messages  "
        f"{rec.size_bytes / 1e6:7.2f} MB"
    )
    return line if rec.newer_version is None else f"{line}  ({rec.newer_version})"


def _weights(store: PresetStore, name: str) -> dict[str, float]:
    """The overrides that re-plan with ``name``'s weights ('recorded': none)."""
    if name == "recorded":
        return {}
    if name == "defaults":
        return DEFAULT_PARAMS.as_dict()
    try:
        return store.load(name).as_dict()
    except PresetError as error:
        raise UserError(str(error)) from None


def _whatif(args: argparse.Namespace) -> int:
    store = PresetStore(args.presets)
    a, b = _weights(store, args.against), _weights(store, args.preset)
    path = Path(args.path)
    if not path.is_file():
        raise UserError(f"{path}: no such recording")
    with RecordingReader(path) as reader:
        result = whatif.compare(reader.plans(), reader.params_at, a, b)
    result = {"a": args.against, "b": args.preset, **result}
    if args.json:
        print(json.dumps(result))
        return 0
    planned = result["frames_planned"]
    print(f"{args.preset} (B) against {args.against} (A), {planned} planned frames")
    print(f"  decisions differ in {result['frames_differ']} ({result['differ_fraction']:.1%})")
    print(
        f"  departing from the recording: A {result['a_departs_fraction']:.1%}, "
        f"B {result['b_departs_fraction']:.1%}"
    )
    for rid, robot in result["per_robot"].items():
        print(f"  robot {rid}: differs in {robot['differ']} of {robot['planned']}")
    return 0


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
        elif args.action == "whatif":
            return _whatif(args)
        else:
            rec = recover(Path(args.path), None if args.output is None else Path(args.output))
            if args.json:
                print(json.dumps(rec.as_dict(), indent=2))
            else:
                print(f"recovered {rec.messages} messages ({rec.duration_s:.1f} s) into {rec.path}")
    except RecordingError as error:
        raise UserError(str(error)) from None
    return 0

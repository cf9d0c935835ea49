"""``maps-console ssl-log {info,export,play}``: SSL log files (docs/league.md).

``info`` summarises a log by its index; ``export`` writes a recording's world as an SSL log;
``play`` sends a log's vision and referee records over UDP at their recorded pace, so a console
(``serve --source ssl:...``) or any league tool can be fed from a file, as from a real game.
"""

from __future__ import annotations

import argparse
import json
import struct
import time
from collections import Counter
from pathlib import Path

from mcap.exceptions import McapError

from server.errors import UserError
from server.league.log import LogError, MessageType, SslLog
from server.league.net import (
    REFEREE_GROUP,
    REFEREE_PORT,
    VISION_GROUP,
    VISION_PORT,
    UdpSender,
    parse_endpoint,
)
from server.league.replay import export_recording
from server.league.view import TeamColour


def add_arguments(parser: argparse.ArgumentParser) -> None:
    actions = parser.add_subparsers(dest="action", required=True, parser_class=type(parser))
    info = actions.add_parser("info", help="records per type, time span, whether it is cut short")
    info.add_argument("path", help="a .log or .log.gz file")
    info.add_argument("--json", action="store_true", help="print JSON")
    export = actions.add_parser("export", help="a recording's world as an SSL log")
    export.add_argument("recording", help="a finished .mcap recording")
    export.add_argument("output", help="the SSL log to write (.log, or .log.gz to gzip it)")
    export.add_argument("--team", choices=[c.value for c in TeamColour], default="yellow")
    play = actions.add_parser("play", help="send a log's vision and referee over UDP, paced")
    play.add_argument("path", help="a .log or .log.gz file")
    play.add_argument("--vision", default=f"{VISION_GROUP}:{VISION_PORT}", help="[GROUP:]PORT")
    play.add_argument("--referee", default=f"{REFEREE_GROUP}:{REFEREE_PORT}", help="[GROUP:]PORT")
    play.add_argument(
        "--interface",
        default="127.0.0.1",
        help="the interface multicast leaves by (default 127.0.0.1: this machine only)",
    )
    play.add_argument("--speed", type=float, default=1.0, help="times the recorded pace")
    play.add_argument("--seconds", type=float, default=None, help="stop after this much log time")


def _info(path: Path) -> dict[str, object]:
    with SslLog(path) as log:
        kinds = Counter(int(t) for t in log.types)
        names = {t.value: t.name for t in MessageType}
        start, end = log.start_ns, log.end_ns
        return {
            "path": str(path),
            "version": log.version,
            "records": len(log),
            "types": {names.get(k, str(k)): n for k, n in sorted(kinds.items())},
            "start_ns": start,
            "end_ns": end,
            "duration_s": 0.0 if start is None or end is None else round((end - start) / 1e9, 3),
            "truncated": log.truncated,
            "problem": log.problem,
        }


def _play(args: argparse.Namespace) -> int:
    if not (args.speed > 0):
        raise UserError(f"--speed {args.speed}: must be positive")
    vision = UdpSender(
        parse_endpoint(args.vision, VISION_GROUP, "--vision"), interface=args.interface
    )
    referee = UdpSender(
        parse_endpoint(args.referee, REFEREE_GROUP, "--referee"), interface=args.interface
    )
    sent = 0
    try:
        with SslLog(Path(args.path)) as log:
            if not len(log):
                return 0
            t0_ns, wall0 = int(log.times_ns[0]), time.monotonic()
            for i in range(len(log)):
                record = log.record(i)
                if record.type not in (MessageType.SSL_VISION_2014, MessageType.SSL_REFBOX_2013):
                    continue
                offset_s = (record.t_ns - t0_ns) / 1e9
                if args.seconds is not None and offset_s > args.seconds:
                    break
                delay = wall0 + offset_s / args.speed - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                out = vision if record.type == MessageType.SSL_VISION_2014 else referee
                sent += int(out.send(record.payload))
    finally:
        vision.close()
        referee.close()
    print(json.dumps({"sent": sent}))
    return 0


def run(args: argparse.Namespace) -> int:
    try:
        if args.action == "info":
            summary = _info(Path(args.path))
            if args.json:
                print(json.dumps(summary, indent=2))
            else:
                print(
                    f"{summary['path']}  {summary['records']} records  "
                    f"{summary['duration_s']} s" + ("  (cut short)" if summary["truncated"] else "")
                )
                for name, count in summary["types"].items():  # type: ignore[attr-defined]
                    print(f"  {name:28s} {count:8d}")
        elif args.action == "export":
            recording = Path(args.recording)
            if not recording.is_file():
                raise UserError(f"{recording}: no such recording")
            try:
                written, skipped = export_recording(
                    recording, Path(args.output), TeamColour(args.team)
                )
            except (McapError, struct.error, EOFError) as error:
                raise UserError(f"{recording}: not a readable recording ({error})") from None
            print(json.dumps({"frames": written, "skipped": skipped, "output": args.output}))
        else:
            return _play(args)
    except LogError as error:
        raise UserError(str(error)) from None
    return 0

"""``maps-console radio {send,listen,decode}``: frame v1 on a real port, for firmware bring-up.

``send`` streams a demo plan to a port as the console would (newest plan only, paced to the
baud rate, HALT_ALL on exit); ``listen`` decodes a port and prints frames as JSON lines;
``decode`` explains a hex dump (from a logic analyser, say).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import time
from typing import Any

from server.errors import UserError
from server.radio.decoder import FrameDecoder
from server.radio.demo import demo_world_and_plan
from server.radio.frame import FrameError, RadioFrame, decode
from server.radio.link import SerialLink, open_port, read_chunk

OPEN_TIMEOUT_S = 2.0


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def _rate_hz(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a rate in Hz, got {text!r}") from None
    if not 0.1 <= value <= 1000.0:
        raise argparse.ArgumentTypeError(f"rate must be in [0.1, 1000] Hz, got {text}")
    return value


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not 0.0 < value < 1e7:
        raise argparse.ArgumentTypeError(f"seconds must be positive, got {text}")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a count, got {text!r}") from None
    if not 0 <= value <= 255:
        raise argparse.ArgumentTypeError(f"count must be in [0, 255], got {value}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="action", required=True)
    send = sub.add_parser("send", help="stream a demo plan to a port, printing link statistics")
    listen = sub.add_parser("listen", help="decode a port and print each frame as a JSON line")
    for action in (send, listen):
        action.add_argument("url", metavar="SERIAL_URL", help="device path or pyserial URL")
        action.add_argument("--baud", type=_positive_int, default=115200, help="default 115200")
        action.add_argument("--seconds", type=_seconds, help="stop after this long (default: ^C)")
    send.add_argument("--rate-hz", type=_rate_hz, default=60.0, help="plans offered per second")
    send.add_argument("--robots", type=_count, default=5, help="home robots in the demo")
    send.add_argument("--opponents", type=_count, default=5, help="opponents in the demo")
    send.add_argument("--json", action="store_true", help="statistics as JSON lines")
    listen.add_argument("--errors", action="store_true", help="print rejected frames too")
    dec = sub.add_parser("decode", help="decode one frame given as hex (spaces allowed)")
    dec.add_argument("hex", nargs="+", help="the frame's bytes, e.g. 09 01 01 ff ... 00")


def run(args: argparse.Namespace) -> int:
    if args.action == "send":
        return _send(args)
    if args.action == "listen":
        return _listen(args)
    return _decode(args)


def _send(args: argparse.Namespace) -> int:
    link = SerialLink(args.url, baud=args.baud)
    try:
        if not link.wait_up(OPEN_TIMEOUT_S):
            raise UserError(link.stats().last_error or f"cannot open {args.url}")
        start = time.monotonic()
        next_report = start + 1.0
        period_s = 1.0 / args.rate_hz
        try:
            while args.seconds is None or time.monotonic() - start < args.seconds:
                world, plan = demo_world_and_plan(
                    time.monotonic_ns(), n_robots=args.robots, n_opponents=args.opponents
                )
                link.send(plan, world)
                if time.monotonic() >= next_report:
                    _report(link, time.monotonic() - start, as_json=args.json)
                    next_report += 1.0
                time.sleep(period_s)
        except KeyboardInterrupt:
            pass  # ^C is how a bring-up session ends; the robots still get HALT_ALL below
    finally:
        link.close()
    _report(link, time.monotonic() - start, as_json=args.json, final=True)
    return 0


def _report(link: SerialLink, elapsed_s: float, *, as_json: bool, final: bool = False) -> None:
    stats = link.stats()
    if as_json:
        record = {"t_s": round(elapsed_s, 3), "final": final, **stats.as_dict()}
        print(json.dumps(record), flush=True)
        return
    state = "closed" if final else "up" if stats.link_up else "DOWN"
    print(
        f"{elapsed_s:7.1f} s  link {state}  {stats.frames_per_s:6.1f} frames/s  "
        f"{stats.bytes_per_s:7.0f} B/s  sent {stats.frames_sent}  stale dropped "
        f"{stats.dropped_stale}  write errors {stats.write_errors}  reconnects "
        f"{stats.reconnects}" + ("" if stats.link_up or final else f"  ({stats.last_error})"),
        flush=True,
    )


def _listen(args: argparse.Namespace) -> int:
    try:
        port = open_port(args.url, args.baud)
    except (OSError, ValueError) as error:
        raise UserError(f"cannot open {args.url}: {error}") from None
    decoder = FrameDecoder()
    start = time.monotonic()
    try:
        while args.seconds is None or time.monotonic() - start < args.seconds:
            try:
                data = read_chunk(port)
            except (OSError, ValueError) as error:
                print(f"maps-console: port lost ({error}); reopening", file=sys.stderr)
                with contextlib.suppress(OSError, ValueError):
                    port.close()
                port = _reopen(args, start)
                if port is None:
                    break
                continue
            for item in decoder.feed_results(data):
                if isinstance(item, RadioFrame):
                    print(json.dumps({"rx_ns": time.monotonic_ns(), **item.as_dict()}), flush=True)
                elif args.errors:
                    print(
                        json.dumps({"rx_ns": time.monotonic_ns(), "error": str(item)}), flush=True
                    )
    except KeyboardInterrupt:
        pass  # ^C ends listening; the counters below still tell how it went
    finally:
        if port is not None:
            with contextlib.suppress(OSError, ValueError):
                port.close()
    counts = decoder.counts()
    print(
        f"frames ok {counts.frames_ok}, crc errors {counts.crc_errors}, malformed "
        f"{counts.malformed}, seq gaps {counts.seq_gaps} ({counts.frames_missed} frames missed)",
        file=sys.stderr,
    )
    return 0


def _reopen(args: argparse.Namespace, start: float) -> Any:
    """A reopened port, or None when ``--seconds`` ran out first."""
    backoff_s = 0.05
    while args.seconds is None or time.monotonic() - start < args.seconds:
        time.sleep(backoff_s)
        try:
            return open_port(args.url, args.baud)
        except (OSError, ValueError):
            backoff_s = min(2 * backoff_s, 0.5)
    return None


def _decode(args: argparse.Namespace) -> int:
    text = "".join(args.hex).replace(":", "").replace(",", "")
    try:
        data = bytes.fromhex(text)
    except ValueError:
        raise UserError(f"not a hex byte string: {' '.join(args.hex)!r}") from None
    try:
        frame = decode(data)
    except FrameError as error:
        raise UserError(f"not a valid v1 frame: {error}") from None
    print(json.dumps(frame.as_dict(), indent=2))
    return 0

"""``maps-console``: the command-line contract of DESIGN.md §3.

Each subcommand lives in ``server.commands.<name>`` with ``add_arguments`` and ``run``; this module
only wires them up and turns bad input into one clear line on stderr and a non-zero exit.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from typing import NoReturn, Protocol, cast

from server import __version__
from server.errors import UserError
from server.textfile import clipped

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130

# (name, one-line help); the module server.commands.<name> implements it (``ssl_log`` is typed
# ``ssl-log``).
COMMANDS: tuple[tuple[str, str], ...] = (
    ("plan", "one planning step on a world snapshot; prints the plan as JSON"),
    ("bench", "the benchmarks: each case's median beside its baseline"),
    ("match", "headless simulated sessions; prints the per-session table and averages"),
    ("radio", "radio frame v1 on a serial port: send a demo stream, listen, decode"),
    ("vision", "the vision pipeline on recorded frames; prints detections per frame"),
    ("serve", "the live console: match loop, API and dashboard (default: the simulator)"),
    ("recordings", "the match recordings on disk: list, info, recover"),
    ("ssl_log", "SSL log files: info, export a recording, play one over UDP"),
    ("replay", "the dashboard in review mode: recordings only, no loop, no radio"),
    ("tune", "weight search by simulated sessions, on a local pool or Ray"),
)


class _Command(Protocol):
    def add_arguments(self, parser: argparse.ArgumentParser) -> None: ...
    def run(self, args: argparse.Namespace) -> int: ...


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line, in the same form as every other error."""

    def error(self, message: str) -> NoReturn:
        raise UserError(f"{self.prog}: {message}")


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The whole command line; with ``only``, the other subcommands' modules are not imported
    (each pulls in its own stack: the simulator, the web server), so a one-shot ``plan`` starts
    quickly."""
    parser = _Parser(prog="maps-console", description="MAPS Console: small-size robot soccer.")
    parser.add_argument("--version", action="version", version=f"maps-console {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, help_text in COMMANDS:
        sub = subparsers.add_parser(name.replace("_", "-"), help=help_text, description=help_text)
        if only is not None and name != only:
            continue
        module = cast(_Command, importlib.import_module(f"server.commands.{name}"))
        module.add_arguments(sub)
        sub.set_defaults(_run=module.run)
    return parser


def _chosen(argv: Sequence[str]) -> str | None:
    names = {name for name, _ in COMMANDS}
    first = next((arg for arg in argv if not arg.startswith("-")), None)
    name = None if first is None else first.replace("-", "_")
    return name if name in names else None


def main(argv: Sequence[str] | None = None) -> int:
    try:
        argv = sys.argv[1:] if argv is None else list(argv)
        args = build_parser(_chosen(argv)).parse_args(argv)
        return int(args._run(args))
    except UserError as error:
        print(f"maps-console: error: {clipped(str(error))}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("maps-console: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return 0

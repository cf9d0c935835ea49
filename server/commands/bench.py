"""``maps-console bench {plan,vision,stream,sim,radio,shutdown,league,replay,replay-page,tune,
all}``: the benchmarks (server/benchmarks/), installed with the package so the command works
wherever it is installed."""

from __future__ import annotations

import argparse
import importlib
import json
from typing import Protocol, cast

from server.benchmarks.harness import Case, format_table
from server.errors import UserError

# Each module defines ``cases(quick: bool) -> list[Case]``.
BENCHMARKS: dict[str, str] = {
    "plan": "server.benchmarks.plan",
    "vision": "server.benchmarks.vision",
    "stream": "server.benchmarks.stream",
    "sim": "server.benchmarks.sim",
    "radio": "server.benchmarks.radio",
    "shutdown": "server.benchmarks.shutdown",
    "league": "server.benchmarks.league",
    "replay": "server.benchmarks.replay",
    "replay-page": "server.benchmarks.replay_page",
    "tune": "server.benchmarks.tune",
}


class _Bench(Protocol):
    def cases(self, quick: bool) -> list[Case]: ...


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("which", choices=[*BENCHMARKS, "all"], help="which benchmark to run")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument(
        "--quick", action="store_true", help="fewer repetitions (a smoke run, not for quoting)"
    )


def run(args: argparse.Namespace) -> int:
    names = list(BENCHMARKS) if args.which == "all" else [args.which]
    cases: list[Case] = []
    for name in names:
        try:
            module = cast(_Bench, importlib.import_module(BENCHMARKS[name]))
        except ModuleNotFoundError as error:
            if error.name != BENCHMARKS[name]:
                raise
            if args.which == "all":
                continue
            raise UserError(f"benchmark '{name}' is not built yet") from None
        cases.extend(module.cases(quick=bool(args.quick)))
    if args.json:
        print(json.dumps({"cases": [case.as_dict() for case in cases]}, indent=2))
    else:
        print(format_table(cases))
    return 0

"""``maps-console tune``: weight search by simulated sessions (DESIGN.md §3, docs/scaling.md).

Prints the table of trials and the held-out verdict, or with ``--json`` one object
``{"trials": [...], "best": {"params": {...}, "objective": x}, "preset": PATH, ...}``. Every
finished job is streamed to the journal (``--out``), so the same command run again after an
interrupt resumes where it stopped.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import sys
from pathlib import Path
from types import FrameType
from typing import Any

from tqdm import tqdm

from server.console.presets import PresetError, PresetStore
from server.errors import UserError
from server.sim.opponents import LAYOUTS
from server.sim.profile import PROFILE_NAMES
from server.tune.backends import Backend, BackendError, LocalPool, OnLost, RayPool
from server.tune.journal import JournalError
from server.tune.objective import OBJECTIVES
from server.tune.report import format_summary
from server.tune.runner import MakeBackend, execute
from server.tune.search import SAMPLERS, TuneConfig, Tuner, best_so_far
from server.tune.space import DEFAULT_PARAMS as DEFAULT_SPACE
from server.tune.space import SpaceError, parse_space

MAX_BUDGET = 10_000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--params",
        help="parameters to search, comma-separated, each optionally name=lo:hi within the "
        f"schema's bounds (default: {','.join(DEFAULT_SPACE)})",
    )
    parser.add_argument("--budget", type=int, default=20, help="trials to run (default 20)")
    parser.add_argument(
        "--sessions-per-trial",
        type=int,
        default=2,
        help="seeds per trial, each played against every opposition (default 2)",
    )
    parser.add_argument(
        "--minutes", type=float, default=1.0, help="running-clock minutes per session (default 1)"
    )
    parser.add_argument(
        "--opponents",
        default="stationary,chaser",
        help=f"oppositions, comma-separated, from {', '.join(LAYOUTS)} (default stationary,chaser)",
    )
    parser.add_argument(
        "--objective",
        choices=list(OBJECTIVES),
        default="goal-diff",
        help="goals per 5 minutes, or result (won 1, drawn 0, lost -1 per session, which a "
        "run of kick-off goals cannot swing); locks and free balls break ties "
        "(default goal-diff)",
    )
    parser.add_argument(
        "--profile",
        choices=PROFILE_NAMES,
        default="modern",
        help="the simulator's robots every session plays with (default modern)",
    )
    parser.add_argument("--sampler", choices=SAMPLERS, default="tpe", help="Optuna's sampler")
    parser.add_argument("--seed", type=int, default=0, help="seed of the sampler and sessions")
    parser.add_argument(
        "--holdout", type=int, default=4, help="held-out seeds that re-score the best (default 4)"
    )
    parser.add_argument("--top", type=int, default=3, help="best trials to re-score (default 3)")
    parser.add_argument(
        "--workers", type=int, default=None, help="processes (default: one per core)"
    )
    parser.add_argument(
        "--window",
        type=int,
        default=None,
        help="trials in flight; with the seed it fixes the search's path (default max(4, workers))",
    )
    parser.add_argument(
        "--ray",
        metavar="ADDRESS|local",
        help="run on Ray: a cluster's HOST:PORT or 'auto', or 'local' for an instance of its own",
    )
    parser.add_argument("--out", type=Path, help="the journal (default tuning/tune-sSEED.jsonl)")
    parser.add_argument("--preset", help="name of the preset to save (default tune-sSEED)")
    parser.add_argument(
        "--presets", type=Path, default=Path("presets"), help="the dashboard's preset folder"
    )
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")


def _check(args: argparse.Namespace) -> None:
    ranges = {
        "budget": (1, MAX_BUDGET),
        "sessions_per_trial": (1, 100),
        "holdout": (2, 100),
        "top": (1, 100),
    }
    for name, (lo, hi) in ranges.items():
        value = getattr(args, name)
        if not lo <= value <= hi:
            raise UserError(f"--{name.replace('_', '-')} must be in [{lo}, {hi}], got {value}")
    if not 0 < args.minutes <= 120:  # also false for NaN
        raise UserError(f"--minutes must be in (0, 120], got {args.minutes}")
    if args.seed < 0:
        raise UserError(f"--seed must be >= 0, got {args.seed}")
    for name in ("workers", "window"):
        value = getattr(args, name)
        if value is not None and value < 1:
            raise UserError(f"--{name} must be at least 1, got {value}")


def build_config(args: argparse.Namespace) -> TuneConfig:
    _check(args)
    try:
        dims = parse_space(args.params)
    except SpaceError as error:
        raise UserError(f"--params: {error}") from None
    opponents = tuple(o.strip() for o in args.opponents.split(",") if o.strip())
    for name in opponents:
        if name not in LAYOUTS:
            raise UserError(f"--opponents: unknown opposition {name!r}; choose from {LAYOUTS}")
    if not opponents:
        raise UserError("--opponents names no opposition")
    workers = args.workers or os.cpu_count() or 1
    return TuneConfig(
        dims=dims,
        budget=args.budget,
        sessions_per_trial=args.sessions_per_trial,
        minutes=args.minutes,
        opponents=opponents,
        objective=args.objective,
        sampler=args.sampler,
        seed=args.seed,
        holdout=args.holdout,
        top=args.top,
        window=args.window or max(4, workers),
        profile=args.profile,
    )


def _backend(ray: str | None, workers: int | None) -> MakeBackend:
    def make(on_lost: OnLost) -> Backend:
        if ray is None:
            return LocalPool(workers or os.cpu_count() or 1, on_lost)
        return RayPool(ray, workers, on_lost)

    return make


def _raise_interrupt(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt


def run(args: argparse.Namespace) -> int:
    config = build_config(args)
    out: Path = args.out or Path("tuning") / f"tune-s{config.seed}.jsonl"
    progress: Any = None
    trials: list[dict[str, Any]] = []

    def on_start(tuner: Tuner) -> None:
        nonlocal progress
        if sys.stderr.isatty():
            progress = tqdm(total=config.budget, initial=tuner.resumed, unit="trial")

    def on_result(record: dict[str, Any]) -> None:
        trials.append(record)
        if progress is not None:
            progress.set_postfix(best=f"{best_so_far(trials):.3f}", refresh=False)
            progress.update()

    previous = signal.signal(signal.SIGTERM, _raise_interrupt)  # a kill ends as cleanly as ^C
    try:
        # Stdout carries only the result: Ray prints its workers' troubles there otherwise.
        with contextlib.redirect_stdout(sys.stderr):
            summary = execute(
                config,
                _backend(args.ray, args.workers),
                out,
                PresetStore(args.presets),
                args.preset or f"tune-s{config.seed}",
                on_start=on_start,
                on_result=on_result,
            )
    except (BackendError, JournalError, PresetError) as error:
        raise UserError(str(error)) from None
    finally:
        if progress is not None:
            progress.close()
        signal.signal(signal.SIGTERM, previous)
    if args.json:
        print(json.dumps(summary))
    else:
        print(format_summary(summary, config.dims))
    return 0 if summary["best"] is not None else 1

"""``maps-console match``: headless simulated sessions (DESIGN.md §3), the paper's §4.2 test.

Prints the per-session table and the averages, or with ``--json`` one object
``{"sessions": [...], "mean": {...}, "config": {...}}``; the same seed gives the same numbers.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from typing import Any

from tqdm import tqdm

from server.errors import UserError
from server.sim.engine import VisionConfig
from server.sim.failures import parse_failures
from server.sim.opponents import LAYOUTS
from server.sim.session import (
    METRICS,
    SessionConfig,
    run_sessions,
    session_configs,
    summarise,
)

MAX_SESSIONS = 1000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--coordination",
        choices=["on", "off"],
        default="on",
        help="MAPS on, or the control arm: every robot told to kick to the goal",
    )
    parser.add_argument(
        "--opponents",
        choices=LAYOUTS,
        default="stationary",
        help="the opposition: a block layout or the moving chaser team",
    )
    parser.add_argument("--sessions", type=int, default=1, help="number of sessions (default 1)")
    parser.add_argument(
        "--minutes", type=float, default=5.0, help="running-clock minutes per session (default 5)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the first session")
    parser.add_argument(
        "--vision",
        choices=["truth"],
        default="truth",
        help="ground-truth poses with noise and latency (the fast default)",
    )
    parser.add_argument(
        "--vision-noise-mm",
        type=float,
        default=2.0,
        help="position noise, standard deviation in mm (default 2)",
    )
    parser.add_argument(
        "--vision-heading-noise-mrad",
        type=float,
        default=20.0,
        help="heading noise, standard deviation in mrad (default 20)",
    )
    parser.add_argument(
        "--vision-latency-ms",
        type=float,
        default=40.0,
        help="vision latency in ms, rounded to whole frames (default 40)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        help="processes to use (default: one per core, at most one per session)",
    )
    parser.add_argument(
        "--fail",
        metavar="ROLE@SECONDS[,...]",
        default=None,
        help="robots that fail (stop obeying) at a running-clock time: a role or 'kicker'",
    )
    parser.add_argument(
        "--reallocation",
        choices=["on", "off"],
        default=None,
        help="the planner's reallocation of failed robots' tasks (default: the parameter's)",
    )
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")


def _configs(args: argparse.Namespace) -> list[SessionConfig]:
    if not 1 <= args.sessions <= MAX_SESSIONS:
        raise UserError(f"--sessions must be in [1, {MAX_SESSIONS}], got {args.sessions}")
    for name in ("minutes", "vision_noise_mm", "vision_heading_noise_mrad", "vision_latency_ms"):
        if not math.isfinite(getattr(args, name)):
            raise UserError(f"--{name.replace('_', '-')} must be finite, got {getattr(args, name)}")
    if not 0 < args.minutes <= 120:
        raise UserError(f"--minutes must be in (0, 120], got {args.minutes}")
    if args.seed < 0:
        raise UserError(f"--seed must be >= 0, got {args.seed}")
    try:
        failures = () if args.fail is None else parse_failures(args.fail)
        vision = VisionConfig(
            noise_m=args.vision_noise_mm / 1000.0,
            heading_noise_rad=args.vision_heading_noise_mrad / 1000.0,
            latency_ms=args.vision_latency_ms,
        )
        base = SessionConfig(
            coordination=args.coordination == "on",
            opponents=args.opponents,
            minutes=args.minutes,
            seed=args.seed,
            vision=vision,
            failures=failures,
            reallocation=None if args.reallocation is None else args.reallocation == "on",
        )
    except ValueError as error:
        raise UserError(str(error)) from None
    return session_configs(base, args.sessions)


def run(args: argparse.Namespace) -> int:
    configs = _configs(args)
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if workers < 1:
        raise UserError(f"--workers must be at least 1, got {workers}")
    workers = min(workers, len(configs))
    progress: Any = None
    if sys.stderr.isatty():
        progress = tqdm(total=len(configs), unit="session", file=sys.stderr)
    try:
        sessions = run_sessions(
            configs, workers=workers, on_done=None if progress is None else progress.update
        )
    finally:
        if progress is not None:
            progress.close()
    summary = summarise(sessions)
    config = {**configs[0].describe(), "sessions": len(configs), "seed": args.seed}
    if args.json:
        mean = {name: stats["mean"] for name, stats in summary.items()}
        sd = {name: stats["sd"] for name, stats in summary.items()}
        print(json.dumps({"sessions": sessions, "mean": mean, "sd": sd, "config": config}))
    else:
        print(format_sessions(sessions, summary))
    return 0


def format_sessions(sessions: list[dict[str, Any]], summary: dict[str, dict[str, float]]) -> str:
    """The per-session table with mean and sd rows, for a terminal."""
    header = ["seed", *METRICS]
    rows = [[str(s["seed"]), *(str(s[name]) for name in METRICS)] for s in sessions]
    rows.append(["mean", *(f"{summary[name]['mean']:.2f}" for name in METRICS)])
    rows.append(["sd", *(f"{summary[name]['sd']:.2f}" for name in METRICS)])
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    return "\n".join(
        "  ".join(cell.rjust(w) for cell, w in zip(row, widths, strict=True))
        for row in [header, *rows]
    )

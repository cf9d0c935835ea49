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
from dataclasses import replace
from typing import Any

from tqdm import tqdm

from server.errors import UserError
from server.sim.failures import parse_failures
from server.sim.opponents import LAYOUTS
from server.sim.profile import PROFILE_NAMES, PROFILES, RobotProfile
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
        "--profile",
        choices=PROFILE_NAMES,
        default="modern",
        help="the robots: modern (a kicker) or rr98 (the paper's RoboRoos '98; docs/simulator.md)",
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
        "--vision-fps",
        type=float,
        default=None,
        help="vision frames a second (default: the profile's, 25; the '98 competition ran 4-8)",
    )
    parser.add_argument(
        "--vision-noise-mm",
        type=float,
        default=None,
        help="position noise, standard deviation in mm (default: the profile's)",
    )
    parser.add_argument(
        "--vision-heading-noise-mrad",
        type=float,
        default=None,
        help="heading noise, standard deviation in mrad (default: the profile's)",
    )
    parser.add_argument(
        "--vision-latency-ms",
        type=float,
        default=None,
        help="vision latency in ms, rounded to whole frames (default: the profile's)",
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
    for name in (
        "minutes",
        "vision_fps",
        "vision_noise_mm",
        "vision_heading_noise_mrad",
        "vision_latency_ms",
    ):
        if getattr(args, name) is not None and not math.isfinite(getattr(args, name)):
            raise UserError(f"--{name.replace('_', '-')} must be finite, got {getattr(args, name)}")
    if not 0 < args.minutes <= 120:
        raise UserError(f"--minutes must be in (0, 120], got {args.minutes}")
    if args.seed < 0:
        raise UserError(f"--seed must be >= 0, got {args.seed}")
    try:
        failures = () if args.fail is None else parse_failures(args.fail)
        base = SessionConfig(
            coordination=args.coordination == "on",
            opponents=args.opponents,
            minutes=args.minutes,
            seed=args.seed,
            profile=_profile(args),
            failures=failures,
            reallocation=None if args.reallocation is None else args.reallocation == "on",
        )
    except ValueError as error:
        raise UserError(str(error)) from None
    return session_configs(base, args.sessions)


def _profile(args: argparse.Namespace) -> RobotProfile:
    """The named profile with any vision flag given in place of its own value."""
    profile = PROFILES[args.profile]
    changes: dict[str, Any] = {}
    if args.vision_fps is not None:
        changes["vision_fps"] = args.vision_fps
    if args.vision_noise_mm is not None:
        changes["vision_noise_m"] = args.vision_noise_mm / 1000.0
    if args.vision_heading_noise_mrad is not None:
        changes["vision_heading_noise_rad"] = args.vision_heading_noise_mrad / 1000.0
    if args.vision_latency_ms is not None:
        changes["vision_latency_ms"] = args.vision_latency_ms
    profile = replace(profile, **changes)
    # The vision limits are VisionConfig's; building it checks them with its own message.
    profile.match_config()
    return profile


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

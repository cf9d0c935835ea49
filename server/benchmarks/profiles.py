"""The experiment per robot profile, per opposition layout, and one quantity at a time.

Part of ``make experiment`` (``server.benchmarks.experiment`` calls ``profile_section``): Tables
1 and 2 for ``rr98`` beside the paper's; the three block layouts for both profiles (Figure 8's
layout is not in the paper's text); a sensitivity table that changes one physical quantity of
``rr98`` at a time; and a PNG of the per-session distributions.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt

from server.sim.metrics import LockRule
from server.sim.profile import PROFILES, RR98, RobotProfile
from server.sim.session import SessionConfig, run_sessions, session_configs

Arms = dict[str, list[dict[str, Any]]]
"""{"on": sessions, "off": sessions}"""

PAPER = {
    "goals_for": (6.6, 4.6),
    "locked_robots": (3.2, 5.0),
    "free_balls": (1.0, 2.4),
}
"""The paper's means (Tables 1 and 2): coordination on, off."""
DIRECTION = {"goals_for": 1, "locked_robots": -1, "free_balls": -1}
LAYOUTS = ("stationary", "stationary-wall", "stationary-spread")
SENSITIVITY: dict[str, dict[str, Any]] = {
    "rr98 as published": {},
    "kicker at 1.8 m/s": {"kicker": True},
    "drive-through 0.7 m/s (not 1.0)": {"drive_through_mps": 0.7},
    "top speed 0.6 m/s, 1.0 m/s² (not 1.0, 1.5)": {
        "max_speed_mps": 0.6,
        "max_accel_mps2": 1.0,
        "drive_through_mps": 0.6,
    },
    "team-mate gap 0.01 m (not 0.15)": {"teammate_gap_m": 0.01},
    "opponent gap 0.15 m (not 0.01)": {"opponent_gap_m": 0.15},
    "vision 6 fps (not 25)": {"vision_fps": 6.0},
    "vision latency 40 ms (not 80)": {"vision_latency_ms": 40.0},
    "radio instant (not 9600 bps)": {"radio_baud": 0},
    "our 98-byte frame v1 on the air (not a 38-byte packet)": {"radio_packet_bytes": 0},
    "ball friction 0.2 m/s² (not 0.4)": {"ball_rolling_decel_mps2": 0.2},
    "ball friction 0.8 m/s² (not 0.4)": {"ball_rolling_decel_mps2": 0.8},
    "lock counted after 4 s still (not 2 s)": {"lock_rule": LockRule(window_s=4.0)},
    "plain drive through team-mates' clearances (not round them)": {"drive_through_others": True},
    "square corners (not 3 cm corner panels)": {"corner_panel_m": 0.0},
}
"""One change at a time; ``lock_rule`` changes how locks are counted, the rest the profile."""


def run_arms(
    profile: RobotProfile,
    opponents: str,
    sessions: int,
    minutes: float,
    workers: int,
    lock_rule: LockRule | None = None,
) -> Arms:
    """Both arms, the same seeds 0 to sessions - 1."""
    configs = []
    for coordination in (True, False):
        base = SessionConfig(
            coordination, opponents, minutes, seed=0, profile=profile, lock_rule=lock_rule
        )
        configs += session_configs(base, sessions)
    results = run_sessions(configs, workers=workers)
    return {"on": results[:sessions], "off": results[sessions:]}


def _mean(rows: list[dict[str, Any]], name: str, per_minutes: float = 0.0) -> float:
    value = statistics.fmean(float(r[name]) for r in rows)
    return value if per_minutes == 0.0 else value * 5.0 / per_minutes


def _directions(arms: Arms) -> str:
    held = [
        name
        for name, sign in DIRECTION.items()
        if (_mean(arms["on"], name) - _mean(arms["off"], name)) * sign > 0
    ]
    return f"{len(held)} of 3" + (f" ({', '.join(held)})" if held else "")


def _within_twice(arms: Arms) -> str:
    """Which of the six table means fall within a factor of two of the paper's."""
    inside = 0
    for name, (paper_on, paper_off) in PAPER.items():
        for arm, paper in (("on", paper_on), ("off", paper_off)):
            ours = _mean(arms[arm], name)
            inside += paper / 2.0 <= ours <= paper * 2.0
    return f"{inside} of 6"


def _row(label: str, arms: Arms, minutes: float = 0.0) -> str:
    cells = []
    for name in PAPER:
        on, off = _mean(arms["on"], name, minutes), _mean(arms["off"], name, minutes)
        cells.append(f"{on:.1f} / {off:.1f}")
    return f"| {label} | {' | '.join(cells)} | {_directions(arms)} | {_within_twice(arms)} |"


HEADER = (
    "| {what} | goals on / off | locks on / off | free balls on / off "
    "| paper's directions held | means within 2x of the paper |\n|---|---|---|---|---|---|"
)


def profile_section(
    by_profile: dict[str, dict[str, Arms]],
    sensitivity: dict[str, Arms],
    sensitivity_minutes: float,
    figure: Path | None,
) -> str:
    """The markdown: per profile and layout, then the sensitivity table and the figure."""
    paper = (
        "| the paper (5 sessions per arm) | 6.6 / 4.6 | 3.2 / 5.0 | 1.0 / 2.4 | 3 of 3 | 6 of 6 |"
    )
    lines = [
        "## Robot profiles: `modern` and `rr98` (docs/simulator.md)",
        "",
        "Means per five-minute session, coordination on / off, seeds from 0 in both arms.",
        "",
        HEADER.format(what="profile, layout (sessions per arm)"),
        paper,
    ]
    for name, layouts in by_profile.items():
        for layout, arms in layouts.items():
            lines.append(_row(f"`{name}`, `{layout}` ({len(arms['on'])})", arms))
    lines += [
        "",
        "### One quantity of `rr98` at a time (the paper's unknowns)",
        "",
        f"{len(next(iter(sensitivity.values()))['on']) if sensitivity else 0} sessions per arm "
        f"of {sensitivity_minutes:g} minutes against `stationary`, scaled to five minutes.",
        "",
        HEADER.format(what="rr98 with"),
        paper,
        *(_row(label, arms, sensitivity_minutes) for label, arms in sensitivity.items()),
        "",
    ]
    if figure is not None:
        lines += [f"![Per-session distributions]({figure.name})", ""]
    return "\n".join(lines)


def plot_sessions(by_profile: dict[str, dict[str, Arms]], path: Path) -> None:
    """Box plots of goals, locks and free balls per session, per profile and arm (stationary)."""
    names = ("goals_for", "locked_robots", "free_balls")
    titles = ("Goals scored", "Locked robots", "Free balls")
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.6))
    for ax, name, title in zip(axes, names, titles, strict=True):
        data, labels = [], []
        for profile, layouts in by_profile.items():
            arms = layouts.get("stationary")
            if arms is None:
                continue
            for arm in ("on", "off"):
                data.append([float(r[name]) for r in arms[arm]])
                labels.append(f"{profile}\n{arm}")
        ax.boxplot(data)
        ax.set_xticks(range(1, len(labels) + 1), labels)
        for x, value in enumerate(PAPER[name], start=0):
            ax.axhline(value, color=("tab:green", "tab:red")[x], lw=1, ls="--")
        ax.set_title(f"{title} (dashed: paper on, off)")
    fig.suptitle("Per-session results against the stationary blocks")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def run_all(
    modern_stationary: Arms | None,
    sessions: int,
    layout_sessions: int,
    minutes: float,
    sensitivity_sessions: int,
    sensitivity_minutes: float,
    workers: int,
) -> tuple[dict[str, dict[str, Arms]], dict[str, Arms]]:
    by_profile: dict[str, dict[str, Arms]] = {}
    for name, profile in PROFILES.items():
        if name == "modern" and modern_stationary is None:
            continue  # rr98 alone (``experiment --profiles-only``)
        by_profile[name] = {}
        for layout in LAYOUTS:
            if name == "modern" and layout == "stationary" and modern_stationary is not None:
                by_profile[name][layout] = modern_stationary
                continue
            n = sessions if layout == "stationary" else layout_sessions
            start = time.perf_counter()
            by_profile[name][layout] = run_arms(profile, layout, n, minutes, workers)
            wall_s = time.perf_counter() - start
            print(f"{name}, {layout}: {2 * n} sessions in {wall_s:.0f} s wall", flush=True)
    sensitivity = {}
    for label, change in SENSITIVITY.items():
        quantities = {k: v for k, v in change.items() if k != "lock_rule"}
        sensitivity[label] = run_arms(
            replace(RR98, **quantities),
            "stationary",
            sensitivity_sessions,
            sensitivity_minutes,
            workers,
            change.get("lock_rule"),
        )
    return by_profile, sensitivity

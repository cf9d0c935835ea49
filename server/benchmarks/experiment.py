"""The paper's experiment (§4.2, Tables 1 and 2) in the simulator; regenerates docs/experiments.md.

Two arms (coordination on: MAPS; off: every robot told to kick to the goal mouth) play the
same seeded sessions against the stationary blocks. Per metric: mean ± sd, a two-sided
Mann–Whitney U test and Welch's t-test; for goal totals, the conditional (binomial) test of two
Poisson counts with equal exposure. Run with ``make experiment`` or
``python -m server.benchmarks.experiment [--sessions N] [--minutes M] [--workers W]``.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
import warnings
from pathlib import Path
from typing import Any

from scipy import stats

from server.benchmarks import profiles
from server.benchmarks.failure_experiment import END as FAILURES_END
from server.benchmarks.failure_experiment import START as FAILURES_START
from server.benchmarks.sim import _realtime_case
from server.maps.params import DEFAULT_PARAMS
from server.sim.session import SessionConfig, build_match, run_sessions, session_configs

PROFILES_HEADING = "## Robot profiles"
"""Where the profile section begins (``--tables-only`` keeps it from there to the failures;
``--profiles-only`` rewrites it from there on)."""

PAPER_ON = {
    "goals_for": [8, 7, 6, 6, 6],
    "goals_against": [0, 0, 0, 0, 0],
    "locked_robots": [3, 3, 4, 2, 4],
    "free_balls": [1, 1, 0, 2, 1],
}
PAPER_OFF = {
    "goals_for": [3, 5, 4, 6, 5],
    "goals_against": [0, 0, 0, 0, 1],
    "locked_robots": [3, 4, 4, 9, 5],
    "free_balls": [2, 5, 3, 0, 2],
}
TABLE_METRICS = ("goals_for", "goals_against", "locked_robots", "free_balls")
EXTRA_METRICS = (
    "possession_pct",
    "collisions",
    "collisions_opponent",
    "locked_time_s",
    "kicks",
    "kicks_on_goal",
)
LABELS = {
    "goals_for": "Goals scored",
    "goals_against": "Goals against",
    "locked_robots": "Locked robots",
    "free_balls": "Free balls",
    "possession_pct": "Possession (%)",
    "collisions": "Home-home collisions",
    "collisions_opponent": "Collisions with blocks",
    "locked_time_s": "Time locked (robot-s)",
    "kicks": "Kicks",
    "kicks_on_goal": "Kicks aimed at the goal mouth",
}
VARIANT_RADIUS_M = 0.30
"""Our first default for ``kick_opponent_radius_m``, kept as the variant to show why it changed."""
NOTES = """
## Where we disagree with the paper, and why

**Goals.** MAPS scores {on_goals:.1f} a session here and the control arm {off_goals:.1f}, so
"on scores more" {goals_verdict}; but both arms score far more than the paper's 6.6 and 4.6,
and the control arm comes much closer to MAPS than it did on the '98 field. The kick counts
above say why:

- *Five shooters against one.* The control arm kicks {off_kicks:.0f} times a session,
  {off_aim:.0f} % of them at the goal mouth (it is told to); MAPS kicks {on_kicks:.0f} times,
  {on_aim:.0f} % at the goal mouth. In the control arm all five robots (the goalie too) go for
  the ball, each with a 1.8 m/s kicker that scores from anywhere on a clear line. They do
  frustrate one another as the paper says ({off_coll:.0f} robot-robot collisions a session
  against {on_coll:.0f}, and more locks), but with five around the ball one of them soon gets
  behind it on the line to the goal. The paper's robots had no kicker ("kicking requires a
  fast drive towards the ball", §2.5), and their navigation kept team-mates further apart
  ("not being able to navigate closer to kick it", §4.2); both make swarming pay less. We did
  not tune our firmware to reproduce that: an exploratory trial during tuning (an earlier
  firmware, a 0.5 m/s kicker, 6 two-minute sessions per arm, not regenerated here) still had
  the control arm ahead, 10.0 goals to 1.7.
- *Where MAPS aims.* The median kick target is {median_kick:.2f} m from the ball and
  {on_goal_pct:.0f} % of targets lie on a line through the goal mouth: MAPS kicks to the lowest
  cell of the kick-to field, which is often open space beside or short of the goal (the paper's
  "pass to the free space", §4.1), not the mouth itself. The field raises a {radius:.2f} m region
  around every opponent. With our first default, 0.30 m, the keeper block's region covered the
  whole mouth and MAPS scored {variant_goals:.1f} a session (the table above) against
  {on_goals:.1f} now; 0.18 m is what a kick must clear (half a robot, the ball and a margin,
  docs/planner.md). The team also spends {defend_pct:.0f} % of the time in defence, because a
  block nearer the ball than our nearest robot counts as the opposition controlling it.

**Locked robots.** MAPS {locks_phrase} ({on_locks:.1f} against {off_locks:.1f}), but both
arms lock several times more often than the paper's 3.2 and 5.0. Our rule counts every 2 s of
pushing against a robot or a block with less than 3 cm of progress, and the robots touch the
blocks often ({on_blocks:.0f} contacts a session with MAPS); the paper's observers probably
counted only deadlocks that were evident from the side of the field.

**Free balls.** Both arms give far more free balls than the paper ({on_fb:.1f} and
{off_fb:.1f} against 1.0 and 2.4), and {fb_phrase}. A ball resting against a block or a wall
needs a robot to come at it from a narrow range of directions; MAPS sends one robot, which
often cannot find one free of the block before ten seconds pass, while five robots in the
control arm try from all sides. In the paper the crowding stopped robots from closing on the
ball; our firmware lets them come closer (8 cm avoidance circles) than the '98 navigation
seems to have done.
"""
# The direction the paper reports for each metric: +1 when "on" should be higher.
PAPER_DIRECTION = {"goals_for": 1, "locked_robots": -1, "free_balls": -1}


def _mean_sd(values: list[float]) -> str:
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.fmean(values):.2f} ± {sd:.2f}"


def _tests(on: list[float], off: list[float]) -> tuple[float, float]:
    """Two-sided p-values: Mann–Whitney U, and Welch's t (nan when both arms are constant)."""
    if len(set(on) | set(off)) <= 1:
        return (1.0, math.nan)
    mw = float(stats.mannwhitneyu(on, off, alternative="two-sided").pvalue)
    with warnings.catch_warnings():
        # scipy warns of precision loss when one arm is constant; the p-value is still right.
        warnings.simplefilter("ignore", RuntimeWarning)
        welch = float(stats.ttest_ind(on, off, equal_var=False).pvalue)
    return (mw, welch)


def _poisson_p(total_on: int, total_off: int) -> float:
    """Equal-exposure comparison of two Poisson counts: given the sum, on ~ Binomial(n, 1/2)."""
    n = total_on + total_off
    return 1.0 if n == 0 else float(stats.binomtest(total_on, n, 0.5).pvalue)


def _fmt_p(p: float) -> str:
    if math.isnan(p):
        return "n/a"
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def kick_target_evidence(sessions: int, minutes: float) -> dict[str, float]:
    """Why MAPS does what it does here: where its kick targets point, and how often it defends."""
    aimed, forward, samples, defend = 0, 0, 0, 0
    distances = []
    for seed in range(sessions):
        match = build_match(SessionConfig(coordination=True, minutes=minutes, seed=seed))
        frames = match.frames_seen
        while match.referee.clock_s < minutes * 60.0:
            match.step()
            plan = match.last_plan
            if match.frames_seen == frames or plan is None:
                continue
            frames = match.frames_seen
            if match.hold_s > 0:
                continue
            samples += 1
            defend += plan.mode.value == "defend"
            kick = plan.for_robot(plan.kicker) if plan.kicker is not None else None
            if kick is None:
                continue
            bx, by, _, _ = match.physics.ball_state()
            dx, dy = kick.target_x_m - bx, kick.target_y_m - by
            distances.append(math.hypot(dx, dy))
            half = match.field.half_length_m
            if dx > 0:
                forward += 1
                aimed += abs(by + dy * (half - bx) / dx) <= match.field.goal_width_m / 2
    return {
        "defend_pct": 100.0 * defend / max(samples, 1),
        "forward_pct": 100.0 * forward / max(len(distances), 1),
        "on_goal_pct": 100.0 * aimed / max(len(distances), 1),
        "median_kick_distance_m": statistics.median(distances) if distances else 0.0,
    }


def table_lines(on: list[dict[str, Any]], off: list[dict[str, Any]]) -> list[str]:
    """Tables 1 and 2 side by side with the paper's, then the goal totals' Poisson test."""
    lines = [
        "| metric | ours: on | ours: off | p (Mann–Whitney) | p (Welch) "
        "| paper: on | paper: off | paper p (M–W) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in TABLE_METRICS + EXTRA_METRICS:
        v_on = [float(s[name]) for s in on]
        v_off = [float(s[name]) for s in off]
        mw, welch = _tests(v_on, v_off)
        if name in PAPER_ON:
            p_on, p_off = PAPER_ON[name], PAPER_OFF[name]
            paper = (
                f"{_mean_sd([float(v) for v in p_on])} | {_mean_sd([float(v) for v in p_off])} "
                f"| {_fmt_p(_tests([float(v) for v in p_on], [float(v) for v in p_off])[0])}"
            )
        else:
            paper = "not reported | not reported | "
        lines.append(
            f"| {LABELS[name]} | {_mean_sd(v_on)} | {_mean_sd(v_off)} | {_fmt_p(mw)} "
            f"| {_fmt_p(welch)} | {paper} |"
        )
    lines += [
        "",
        "Goal totals over all sessions (Poisson counts, equal exposure; the test is "
        "the conditional binomial one):",
        "",
    ]
    for name in ("goals_for", "goals_against"):
        t_on, t_off = sum(s[name] for s in on), sum(s[name] for s in off)
        paper_p = _poisson_p(sum(PAPER_ON[name]), sum(PAPER_OFF[name]))
        lines.append(
            f"- {LABELS[name]}: on {t_on}, off {t_off}, p = {_fmt_p(_poisson_p(t_on, t_off))} "
            f"(paper: {sum(PAPER_ON[name])} vs {sum(PAPER_OFF[name])}, p = {_fmt_p(paper_p)})"
        )
    return lines


def direction_lines(on: list[dict[str, Any]], off: list[dict[str, Any]]) -> list[str]:
    """Whether each of the paper's three directions holds in these sessions."""
    lines = []
    for name, sign in PAPER_DIRECTION.items():
        m_on = statistics.fmean(float(s[name]) for s in on)
        m_off = statistics.fmean(float(s[name]) for s in off)
        holds = (m_on - m_off) * sign > 0
        verb = {
            "goals_for": "scores more",
            "locked_robots": "locks less",
            "free_balls": "gives fewer free balls",
        }[name]
        lines.append(
            f"- On {verb}: {'holds' if holds else 'does not hold'} "
            f"({m_on:.2f} on vs {m_off:.2f} off)."
        )
    return lines


def render(
    on: list[dict[str, Any]],
    off: list[dict[str, Any]],
    args: argparse.Namespace,
    wall_s: float,
    realtime: dict[str, float],
    evidence: dict[str, float],
    variant: list[dict[str, Any]],
) -> str:
    lines = [
        "# The paper's experiment in the simulator (Tables 1 and 2)",
        "",
        "Generated by `make experiment` (`python -m server.benchmarks.experiment`); "
        "do not edit by hand.",
        f"{len(on)} sessions per arm of {args.minutes:g} minutes of running clock against the "
        f"`{args.opponents}` blocks (docs/simulator.md), seeds 0 to {len(on) - 1} in both arms, "
        "ground-truth vision with the default noise (2 mm, 20 mrad) and latency (40 ms). "
        "The paper ran five sessions per arm on real robots.",
        "",
        "## Tables 1 and 2, ours beside the paper's",
        "",
    ]
    lines += table_lines(on, off)
    lines += ["", "## Do the paper's directions hold here?", ""]
    lines += direction_lines(on, off)
    lines += [
        "",
        "## Evidence on MAPS's play here",
        "",
        f"Measured over {args.evidence_sessions} MAPS sessions of {args.evidence_minutes:g} "
        "minutes, at every plan while the clock ran:",
        "",
        f"- the team was in defence (`mode = defend`) {evidence['defend_pct']:.0f} % of the time: "
        "the blocks count as opponents, and one of them is often nearer the ball than we are;",
        f"- {evidence['forward_pct']:.0f} % of the kicker's targets lay ahead of the ball, and "
        f"{evidence['on_goal_pct']:.0f} % of them on a line through the goal mouth;",
        f"- the median kick target was {evidence['median_kick_distance_m']:.2f} m from the ball.",
        "",
        f"## MAPS with our first default for `kick_opponent_radius_m` ("
        f"{VARIANT_RADIUS_M} m instead of {DEFAULT_PARAMS.kick_opponent_radius_m} m)",
        "",
        f"{len(variant)} sessions (seeds 0 to {len(variant) - 1}), everything else as above. "
        "The default changed to the present value after this comparison (docs/planner.md).",
        "",
        "| metric | on, default | on, first default | off |",
        "|---|---|---|---|",
        *(
            f"| {LABELS[name]} | {_mean_sd([float(s[name]) for s in on[: len(variant)]])} "
            f"| {_mean_sd([float(s[name]) for s in variant])} "
            f"| {_mean_sd([float(s[name]) for s in off[: len(variant)]])} |"
            for name in TABLE_METRICS
        ),
        "",
        "## Performance",
        "",
        f"- This run: {2 * len(on)} sessions of {args.minutes:g} min on {args.workers} worker(s) "
        f"took {wall_s:.0f} s wall (target for 2 x 30 x 5 min: at most 300 s on 2 cores).",
        f"- One core, 5v5 (MAPS against the blocks), ground-truth vision: "
        f"{realtime['realtime_factor']:.0f}x real time (target at least 150x); the bare pymunk "
        f"stepping of the same bodies runs at {realtime['floor_factor']:.0f}x.",
        "",
    ]

    def mean(rows: list[dict[str, Any]], name: str) -> float:
        return statistics.fmean(float(r[name]) for r in rows)

    on_goals, off_goals = mean(on, "goals_for"), mean(off, "goals_for")
    lines += [
        NOTES.format(
            on_goals=on_goals,
            off_goals=off_goals,
            goals_verdict="holds" if on_goals > off_goals else "does not hold",
            off_coll=mean(off, "collisions"),
            on_coll=mean(on, "collisions"),
            on_goal_pct=evidence["on_goal_pct"],
            median_kick=evidence["median_kick_distance_m"],
            radius=DEFAULT_PARAMS.kick_opponent_radius_m,
            variant_goals=mean(variant, "goals_for"),
            defend_pct=evidence["defend_pct"],
            on_locks=mean(on, "locked_robots"),
            off_locks=mean(off, "locked_robots"),
            on_blocks=mean(on, "collisions_opponent"),
            on_kicks=mean(on, "kicks"),
            off_kicks=mean(off, "kicks"),
            on_aim=100.0
            * sum(r["kicks_on_goal"] for r in on)
            / max(sum(r["kicks"] for r in on), 1),
            off_aim=100.0
            * sum(r["kicks_on_goal"] for r in off)
            / max(sum(r["kicks"] for r in off), 1),
            variant_off=mean(off[: len(variant)], "goals_for"),
            variant_base=mean(on[: len(variant)], "goals_for"),
            on_fb=mean(on, "free_balls"),
            off_fb=mean(off, "free_balls"),
            locks_phrase="locks less, as in the paper"
            if mean(on, "locked_robots") < mean(off, "locked_robots")
            else "does not lock less, unlike the paper",
            fb_phrase="MAPS gives fewer, as in the paper"
            if mean(on, "free_balls") < mean(off, "free_balls")
            else "MAPS gives more than the control arm, so that direction does not hold",
        ).strip(),
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sessions", type=int, default=30)
    parser.add_argument("--minutes", type=float, default=5.0)
    parser.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    parser.add_argument("--opponents", default="stationary")
    parser.add_argument("--evidence-sessions", type=int, default=3)
    parser.add_argument("--evidence-minutes", type=float, default=2.0)
    parser.add_argument("--variant-sessions", type=int, default=10)
    parser.add_argument("--layout-sessions", type=int, default=10)
    parser.add_argument("--sensitivity-sessions", type=int, default=6)
    parser.add_argument("--sensitivity-minutes", type=float, default=2.0)
    parser.add_argument("--output", type=Path, default=Path("docs/experiments.md"))
    parser.add_argument(
        "--tables-only",
        action="store_true",
        help="regenerate Tables 1 and 2 only; keep the document's robot-profile section as it is",
    )
    parser.add_argument(
        "--profiles-only",
        action="store_true",
        help="regenerate the rr98 part only (its tables, layouts and sensitivity); keep the "
        "document's Tables 1 and 2 for modern as they are",
    )
    args = parser.parse_args(argv)
    if args.profiles_only:
        return _profiles_only(args)
    configs = []
    for coordination in (True, False):
        base = SessionConfig(coordination, args.opponents, args.minutes, seed=0)
        configs += session_configs(base, args.sessions)
    start = time.perf_counter()
    results = run_sessions(configs, workers=args.workers)
    wall_s = time.perf_counter() - start
    print(f"modern, {args.opponents}: {len(configs)} sessions in {wall_s:.0f} s wall", flush=True)
    on, off = results[: args.sessions], results[args.sessions :]
    case = _realtime_case("realtime", SessionConfig(coordination=True), 30.0)
    realtime = {
        "realtime_factor": 1e6 / case.median_us,
        "floor_factor": 1e6 / case.baseline_median_us,
    }
    evidence = kick_target_evidence(args.evidence_sessions, args.evidence_minutes)
    changed = DEFAULT_PARAMS.updated({"kick_opponent_radius_m": VARIANT_RADIUS_M})
    variant_base = SessionConfig(True, args.opponents, args.minutes, seed=0, params=changed)
    variant = run_sessions(
        session_configs(variant_base, min(args.variant_sessions, args.sessions)),
        workers=args.workers,
    )
    old = args.output.read_text(encoding="utf-8") if args.output.exists() else ""
    document = render(on, off, args, wall_s, realtime, evidence, variant)
    if args.tables_only and PROFILES_HEADING in old:
        kept = PROFILES_HEADING + old.partition(PROFILES_HEADING)[2].partition(FAILURES_START)[0]
        document += "\n" + kept.rstrip("\n") + "\n"
    else:
        by_profile, sensitivity = _run_profiles(args, {"on": on, "off": off})
        figure = args.output.with_name("experiments-sessions.png")
        args.output.parent.mkdir(parents=True, exist_ok=True)
        profiles.plot_sessions(by_profile, figure)
        document += "\n" + _profile_part(by_profile, sensitivity, args, figure)
    _write(args.output, document)
    print(f"wrote {args.output} ({2 * args.sessions} sessions in {wall_s:.0f} s)")
    return 0


def _run_profiles(
    args: argparse.Namespace, modern_stationary: profiles.Arms | None
) -> tuple[dict[str, dict[str, profiles.Arms]], dict[str, profiles.Arms]]:
    """The profiles per layout and the sensitivity rows (modern too when its arms are given)."""
    return profiles.run_all(
        modern_stationary,
        args.sessions,
        args.layout_sessions,
        args.minutes,
        args.sensitivity_sessions,
        args.sensitivity_minutes,
        args.workers,
    )


def _profiles_only(args: argparse.Namespace) -> int:
    """The rr98 part alone, after the document's own Tables 1 and 2 for modern."""
    old = args.output.read_text(encoding="utf-8") if args.output.exists() else ""
    by_profile, sensitivity = _run_profiles(args, None)
    figure = args.output.with_name("experiments-sessions.png")
    profiles.plot_sessions(by_profile, figure)
    top = old.partition(PROFILES_HEADING)[0].partition(FAILURES_START)[0].rstrip("\n")
    _write(args.output, top + "\n\n" + _profile_part(by_profile, sensitivity, args, figure))
    print(f"wrote {args.output} (the rr98 part)")
    return 0


def _profile_part(
    by_profile: dict[str, dict[str, profiles.Arms]],
    sensitivity: dict[str, profiles.Arms],
    args: argparse.Namespace,
    figure: Path,
) -> str:
    """From PROFILES_HEADING on: the profiles and layouts, the sensitivity, rr98's tables."""
    document = profiles.profile_section(by_profile, sensitivity, args.sensitivity_minutes, figure)
    rr98 = by_profile["rr98"]["stationary"]
    document += "\n" + "\n".join(
        [
            "### Tables 1 and 2 with the paper's robots (`--profile rr98`)",
            "",
            f"{len(rr98['on'])} sessions per arm of {args.minutes:g} minutes against the "
            f"`{args.opponents}` blocks, seeds 0 to {len(rr98['on']) - 1} in both arms, the "
            "`rr98` profile's vision and radio (docs/simulator.md); everything else as above.",
            "",
            *table_lines(rr98["on"], rr98["off"]),
            "",
            *direction_lines(rr98["on"], rr98["off"]),
            "",
            "Why `rr98`'s figures land where they do, and what its ball approach is: "
            'docs/simulator.md ("What the `rr98` profile shows", "The `rr98` ball approach").',
            "",
        ]
    )
    return document


def _write(output: Path, document: str) -> None:
    """Write the document, keeping the section benchmarks.failure_experiment writes."""
    if output.exists():
        old = output.read_text(encoding="utf-8")
        if FAILURES_START in old and FAILURES_END in old:
            kept = FAILURES_START + old.partition(FAILURES_START)[2].partition(FAILURES_END)[0]
            document = document.rstrip("\n") + "\n\n" + kept + FAILURES_END + "\n"
    output.parent.mkdir(parents=True, exist_ok=True)
    output.write_text(document, encoding="utf-8")


if __name__ == "__main__":
    raise SystemExit(main())

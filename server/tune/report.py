"""A tune for people: the table of trials and held-out scores, and the PNG plot of the search."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from server.tune.space import Dimension


def _cell(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.3f}" if abs(value) < 1000 else f"{value:.0f}"
    return str(value)


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    return [
        "  ".join(cell.rjust(w) for cell, w in zip(row, widths, strict=True))
        for row in [header, *rows]
    ]


def format_summary(summary: dict[str, Any], dims: tuple[Dimension, ...]) -> str:
    """Every trial, then the held-out re-scores against the defaults, then the verdict."""
    names = [d.name for d in dims]
    opponents = sorted({o for t in summary["trials"] for o in (t.get("per_opponent") or {})})
    header = ["trial", "state", "objective", *(f"gd5:{o}" for o in opponents), *names]
    rows = []
    for t in summary["trials"]:
        per = t.get("per_opponent") or {}
        rows.append(
            [
                str(t["trial"]),
                t["state"],
                _cell(t["objective"]),
                *(_cell(per.get(o)) for o in opponents),
                *(_cell(t["params"][n]) for n in names),
            ]
        )
    lines = _table(header, rows)
    failed = [t for t in summary["trials"] if t["state"] == "failed"]
    for t in failed:
        lines.append(f"trial {t['trial']} failed: {t.get('error')}")
    lines.append("")
    lines += _holdout_lines(summary)
    if summary.get("preset"):
        lines.append(f"preset: {summary['preset']}")
    if summary.get("plot"):
        lines.append(f"plot: {summary['plot']}")
    return "\n".join(lines)


def _interval(ci: dict[str, Any] | None) -> str:
    if not ci or ci.get("ci_low") is None:
        return "-"
    return f"[{ci['ci_low']:.3f}, {ci['ci_high']:.3f}]"


def _holdout_lines(summary: dict[str, Any]) -> list[str]:
    """The held-out re-scores: each arm's mean and 95 % interval, the paired difference from
    the defaults with its interval, and the verdict, so the winner is seen not to be luck."""
    config = summary.get("config") or {}
    seeds = summary.get("holdout_seeds") or []
    opponents = config.get("opponents") or []
    defaults = summary["defaults"]
    lines = [
        f"held-out: {len(seeds)} seeds ({_span(seeds)}) x {len(opponents) or '?'} oppositions, "
        f"objective {config.get('objective', '?')}, profile {config.get('profile', 'modern')}; "
        "the defaults and each re-scored trial play the same sessions",
        f"defaults: training {_cell(defaults['objective'])}, held-out "
        f"{_cell(defaults['holdout_objective'])} {_interval(defaults.get('holdout_ci'))}",
    ]
    header = ["trial", "train", "held-out", "95% interval", "vs defaults", "se", "interval"]
    rows = []
    for e in summary["holdout"]:
        vs = e.get("vs_defaults") or {}
        rows.append(
            [
                str(e["trial"]),
                _cell(e["train_objective"]),
                _cell(e["objective"]),
                _interval(e.get("holdout_ci")),
                _cell(vs.get("diff")),
                _cell(vs.get("se")),
                _interval(vs) + " " + noise_word(vs),
            ]
        )
    lines += _table(header, rows)
    best = summary.get("best")
    lines.append("")
    if best is None:
        lines.append("no trial finished: no best weights")
        return lines
    vs = best["vs_defaults"]
    verdict = verdict_words(vs)
    lines.append(
        f"best: trial {best['trial']}, held-out {_cell(best['objective'])} against the "
        f"defaults' {_cell(defaults['holdout_objective'])}: {_cell(vs['diff'])} ± "
        f"{_cell(vs.get('z', 2.0) * vs['se'])} (paired, {vs.get('sessions', '?')} sessions, "
        f"interval {_interval(vs)}): {verdict}"
    )
    lines.append("  " + ", ".join(f"{k}={v:g}" for k, v in best["params"].items()))
    return lines


def noise_word(vs: dict[str, Any]) -> str:
    """Where the paired interval lies: above zero, below zero, or across it."""
    if vs.get("beats"):
        return "beyond noise"
    high = vs.get("ci_high")
    return "worse beyond noise" if high is not None and high < 0.0 else "within noise"


def verdict_words(vs: dict[str, Any]) -> str:
    """The held-out verdict in words: a tuned trial can also lose to the defaults for sure."""
    word = noise_word(vs)
    if word == "beyond noise":
        return "beats the defaults beyond the noise"
    if word == "worse beyond noise":
        return "worse than the defaults beyond the noise"
    return "within the noise"


def _span(seeds: list[int]) -> str:
    return f"{seeds[0]}..{seeds[-1]}" if seeds else "none"


def plot(summary: dict[str, Any], dims: tuple[Dimension, ...], path: Path) -> Path:
    """Objective against trial (with the best so far and the defaults), and each parameter
    against the objective, as one PNG."""
    import matplotlib  # noqa: PLC0415 (only a finished tune pays for the import)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    trials = summary["trials"]
    done = [t for t in trials if t["objective"] is not None]
    failed = [t["trial"] for t in trials if t["objective"] is None]
    panels = 1 + len(dims)
    cols = min(3, panels)
    rows = (panels + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.4 * rows), squeeze=False)
    ax = axes[0][0]
    xs, ys = [t["trial"] for t in done], [t["objective"] for t in done]
    ax.scatter(xs, ys, s=14, label="trial")
    best, running = float("-inf"), []
    for y in ys:
        best = max(best, y)
        running.append(best)
    ax.step(xs, running, where="post", color="C1", label="best so far")
    if summary["defaults"]["objective"] is not None:
        ax.axhline(summary["defaults"]["objective"], color="grey", ls="--", label="defaults")
    if failed:
        ax.scatter(failed, [min(ys, default=0.0)] * len(failed), marker="x", c="C3", label="failed")
    ax.set_xlabel("trial")
    ax.set_ylabel("objective (training seeds)")
    ax.legend(fontsize=7)
    for i, dim in enumerate(dims, start=1):
        ax = axes[i // cols][i % cols]
        ax.scatter([t["params"][dim.name] for t in done], ys, s=14)
        ax.axvline(dim.default, color="grey", ls="--")
        ax.set_xlim(dim.low, dim.high)
        ax.set_xlabel(dim.name)
        ax.set_ylabel("objective")
    for j in range(panels, rows * cols):
        axes[j // cols][j % cols].axis("off")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path

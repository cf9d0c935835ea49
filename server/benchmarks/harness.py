"""Timing helpers shared by every benchmark: medians of repeated runs, and the case record.

A case is always paired with a baseline measured in the same process, so the ratio means
something on a noisy shared machine (DESIGN.md §3, ``bench`` output).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True, slots=True)
class Case:
    name: str
    median_us: float
    baseline: str
    baseline_median_us: float
    target_us: float | None = None
    """The issue's target for this case, if it has one (for the note and the table)."""
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def ratio(self) -> float:
        return self.median_us / self.baseline_median_us if self.baseline_median_us > 0 else 0.0

    def as_dict(self) -> dict[str, Any]:
        record: dict[str, Any] = {
            "name": self.name,
            "median_us": round(self.median_us, 3),
            "baseline": self.baseline,
            "baseline_median_us": round(self.baseline_median_us, 3),
            "ratio": round(self.ratio, 4),
        }
        if self.target_us is not None:
            record["target_us"] = self.target_us
            record["meets_target"] = self.median_us <= self.target_us
        record.update(self.extra)
        return record


def median_us(
    fn: Callable[[], object],
    *,
    min_time_s: float = 0.2,
    repeat: int = 7,
    clock: Callable[[], float] = time.perf_counter,
) -> float:
    """Median time of one call of ``fn`` in microseconds: wall time, or with
    ``clock=time.thread_time`` the CPU time of the calling thread (what a computation costs,
    which on a shared machine wall time overstates by the neighbours' share of the cores).

    Each of ``repeat`` samples runs ``fn`` in a batch long enough (about min_time_s / repeat) to
    swamp the timer's resolution; the median over samples resists a noisy neighbour.
    """
    fn()  # warm up: JIT compilation, caches
    start = time.perf_counter()
    fn()
    one_s = max(time.perf_counter() - start, 1e-7)
    number = max(1, int(min_time_s / repeat / one_s))
    samples = []
    for _ in range(repeat):
        start = clock()
        for _ in range(number):
            fn()
        samples.append((clock() - start) / number * 1e6)
    return statistics.median(samples)


def format_table(cases: list[Case]) -> str:
    """A plain-text table of cases for a terminal."""
    rows = [("case", "median", "baseline", "baseline median", "ratio", "target")]
    for case in cases:
        target = "" if case.target_us is None else _fmt_us(case.target_us)
        if case.target_us is not None:
            target += " ok" if case.median_us <= case.target_us else " MISSED"
        rows.append(
            (
                case.name,
                _fmt_us(case.median_us),
                case.baseline,
                _fmt_us(case.baseline_median_us),
                f"{case.ratio:.3f}",
                target,
            )
        )
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    return "\n".join(
        "  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)) for row in rows
    )


def _fmt_us(value_us: float) -> str:
    if value_us >= 1e6:
        return f"{value_us / 1e6:.3f} s"
    if value_us >= 1e3:
        return f"{value_us / 1e3:.3f} ms"
    return f"{value_us:.2f} us"

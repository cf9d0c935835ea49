"""The fault battery's table: each fault test adds the rows of what it tried, how many times and
what was lost; the session prints them as one table (``make test-faults`` runs them all at full
count, ``make test`` at a short count). docs/reliability.md publishes the table."""

from __future__ import annotations

import os
from dataclasses import dataclass, field

FULL = os.environ.get("MAPS_FAULTS", "") == "full"
"""``MAPS_FAULTS=full``: the battery's full counts (make test-faults)."""


def count(short: int, full: int) -> int:
    """How many times to try a fault: ``full`` in the battery, ``short`` in make test."""
    return full if FULL else short


@dataclass
class Row:
    case: str
    tried: int
    lost: str
    bound: str
    test: str
    outcome: str = "passed"


@dataclass
class FaultTable:
    rows: list[Row] = field(default_factory=list)
    outcomes: dict[str, str] = field(default_factory=dict)
    defaults: dict[str, str] = field(default_factory=dict)

    def add(self, test: str, case: str, tried: int, lost: str, bound: str) -> None:
        self.rows.append(Row(case, tried, lost, bound, test))

    def lines(self) -> list[str]:
        rows = list(self.rows)
        recorded = {r.test for r in rows}
        for test, case in self.defaults.items():
            if test not in recorded and test in self.outcomes:
                rows.append(Row(case, 1, "nothing", "nothing", test))
        for row in rows:
            row.outcome = self.outcomes.get(row.test, "not run")
        header = ("fault", "tried", "lost", "bound", "result")
        body = [(r.case, str(r.tried), r.lost, r.bound, r.outcome) for r in rows]
        widths = [max(len(x[i]) for x in [header, *body]) for i in range(len(header))]
        fmt = " | ".join(f"{{:{'>' if i == 1 else '<'}{w}}}" for i, w in enumerate(widths))
        rule = "-+-".join("-" * w for w in widths)
        title = f"fault battery ({'full' if FULL else 'short'} counts)"
        return [title, fmt.format(*header), rule, *(fmt.format(*r) for r in body)]


class FaultRecorder:
    """What a test gets from the ``faults`` fixture: ``faults.row(...)`` adds one table row."""

    def __init__(self, table: FaultTable, test: str) -> None:
        self._table, self._test = table, test

    def row(self, case: str, tried: int, lost: str = "nothing", bound: str = "nothing") -> None:
        self._table.add(self._test, case, tried, lost, bound)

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
    promise: str


@dataclass
class FaultTable:
    """Rows by test function (parametrised cases are one row), in collection order."""

    cases: dict[str, str] = field(default_factory=dict)
    """test function id -> what it tries (its docstring's first paragraph, or its name)."""
    rows: dict[str, list[Row]] = field(default_factory=dict)
    outcomes: dict[str, list[str]] = field(default_factory=dict)

    def add(self, test: str, row: Row) -> None:
        self.rows.setdefault(test, []).append(row)

    def lines(self) -> list[str]:
        body = []
        for test, case in self.cases.items():
            outcomes = self.outcomes.get(test)
            if not outcomes:
                continue
            result = "FAILED" if "failed" in outcomes else "passed"
            if set(outcomes) == {"skipped"}:
                result = "skipped"
            rows = self.rows.get(test) or [Row(case, len(outcomes), "nothing", "nothing lost")]
            body += [(r.case, str(r.tried), r.lost, r.promise, result) for r in rows]
        header = ("fault", "tried", "lost", "promise", "result")
        widths = [max(len(x[i]) for x in [header, *body]) for i in range(len(header))]
        fmt = " | ".join(f"{{:{'>' if i == 1 else '<'}{w}}}" for i, w in enumerate(widths))
        rule = "-+-".join("-" * w for w in widths)
        title = f"fault battery ({'full' if FULL else 'short'} counts: {len(body)} rows)"
        return [title, fmt.format(*header), rule, *(fmt.format(*r) for r in body)]


def function_id(nodeid: str) -> str:
    """A test function's id, without its parameters."""
    return nodeid.split("[", 1)[0]


class FaultRecorder:
    """What a test gets from the ``faults`` fixture: ``faults.row(...)`` adds one table row."""

    def __init__(self, table: FaultTable, nodeid: str) -> None:
        self._table, self._test = table, function_id(nodeid)

    def row(
        self, case: str, tried: int, lost: str = "nothing", promise: str = "nothing lost"
    ) -> None:
        self._table.add(self._test, Row(case, tried, lost, promise))

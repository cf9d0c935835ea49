"""Session-wide hooks: the fault battery's table (tests/faults/battery.py), printed at the end of
any run that included tests marked ``faults``."""

from __future__ import annotations

from collections.abc import Generator

import pytest

from tests.faults.battery import FaultRecorder, FaultTable, function_id

TABLE = pytest.StashKey[FaultTable]()


def pytest_configure(config: pytest.Config) -> None:
    config.stash[TABLE] = FaultTable()


@pytest.fixture
def faults(request: pytest.FixtureRequest) -> FaultRecorder:
    """Adds this test's rows to the fault table."""
    return FaultRecorder(request.config.stash[TABLE], request.node.nodeid)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    table = config.stash[TABLE]
    for item in items:
        if item.get_closest_marker("faults") is not None:
            doc = getattr(getattr(item, "function", None), "__doc__", None)
            name = item.name.split("[")[0].removeprefix("test_").replace("_", " ")
            case = " ".join(doc.split("\n\n")[0].split()) if doc else name
            table.cases.setdefault(function_id(item.nodeid), case)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(
    item: pytest.Item, call: pytest.CallInfo[None]
) -> Generator[None, pytest.TestReport, pytest.TestReport]:
    report = yield
    table = item.config.stash[TABLE]
    test = function_id(item.nodeid)
    # One outcome per test: its call, or the setup that failed or skipped it.
    if test in table.cases and (report.when == "call" or report.outcome != "passed"):
        table.outcomes.setdefault(test, []).append(report.outcome)
    return report


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    table = terminalreporter.config.stash[TABLE]
    if table.outcomes:
        terminalreporter.write_line("")
        for line in table.lines():
            terminalreporter.write_line(line)

"""schemathesis against the console's OpenAPI spec on a real server, with the token: no 5xx.

Each operation gets valid (positive) and invalid (negative) cases from its schema; at least
1,000 cases in all. Driven through hypothesis directly (one test), not the pytest plugin.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from hypothesis.errors import Unsatisfiable
from schemathesis.checks import not_a_server_error

from server.console.app import create_app
from server.console.settings import ConsoleSettings
from tests.console.servers import TOKEN, ServerThread

# Every operation gets 160 cases: on a loaded 2-core machine the whole run passes 300 s.
pytestmark = [pytest.mark.slow, pytest.mark.timeout(900)]
EXAMPLES = {schemathesis.GenerationMode.POSITIVE: 80, schemathesis.GenerationMode.NEGATIVE: 80}


@pytest.mark.timeout(900)  # 160 cases for each of some 30 operations, on a shared machine
def test_no_input_makes_the_server_fail(tmp_path: Path) -> None:
    console_settings = ConsoleSettings(
        token=TOKEN,
        record=None,
        presets=tmp_path / "presets",
        calibrations=tmp_path / "calibrations",
        tuning=tmp_path / "tuning",
    )
    app = create_app(console_settings)
    ran: list[tuple[str, int]] = []
    with ServerThread(app) as server:
        schema = schemathesis.openapi.from_url(f"{server.base_url}/openapi.json")
        operations = [result.ok() for result in schema.get_all_operations()]
        for operation in operations:
            for mode, examples in EXAMPLES.items():
                try:
                    strategy = operation.as_strategy(generation_mode=mode)
                except Exception:  # no negative form (an operation without inputs)
                    continue

                @given(strategy)
                @settings(
                    max_examples=examples,
                    deadline=None,
                    database=None,
                    suppress_health_check=list(HealthCheck),
                )
                def check(case: schemathesis.Case) -> None:
                    response = case.call(
                        base_url=server.base_url,
                        headers={"Authorization": f"Bearer {TOKEN}"},
                        timeout=10,
                    )
                    ran.append((case.operation.label, response.status_code))
                    case.validate_response(response, checks=[not_a_server_error])

                try:
                    check()
                except Unsatisfiable:  # nothing invalid to send: an operation without inputs
                    assert mode is schemathesis.GenerationMode.NEGATIVE
    assert len(ran) >= 1000, f"{len(ran)} cases"
    assert len({label for label, _ in ran}) == len(operations) >= 12
    assert {status for _, status in ran} >= {200, 422}

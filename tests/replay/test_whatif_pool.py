"""What-if in worker processes: a range cut into slices, re-planned in spawned workers from the
file, gives the answer one process gives (every count, every changed frame, in order)."""

from __future__ import annotations

from typing import Any

from server.recording import whatif
from server.recording.reader import RecordingReader
from server.recording.whatif_pool import WhatIfPool
from tests.replay.conftest import Recorded

OVERRIDES = {"kick_opponent_height": 300.0}


def _decisions(answer: dict[str, Any]) -> dict[str, Any]:
    """The answer without the re-plans' own timing (``elapsed_us`` differs run to run)."""
    for frame in answer["frames"]:
        for plan in (frame["recorded"], frame["replanned"]):
            plan.pop("elapsed_us")
    return answer


def test_slices_in_worker_processes_give_the_one_process_answer(recorded: Recorded) -> None:
    with RecordingReader(recorded.path) as reader:
        alone = whatif.replan(reader.plans(), reader.params_at, OVERRIDES)
        pool = WhatIfPool(2, slice_min_ns=1_000_000_000)  # 1 s slices: the 10 s recording splits
        try:
            split = pool.replan(reader, None, None, OVERRIDES)
            assert pool.started  # the workers did the work
            again = pool.replan(reader, reader.start_ns + 2_000_000_000, None, {})
        finally:
            pool.close()
    assert alone.changed > 0
    assert _decisions(split.as_dict()) == _decisions(alone.as_dict())
    assert again.changed == 0
    assert 0 < again.planned < alone.planned

"""What-if's memory decoder: every recorded tick's memory, read straight into the fast frame's
arrays, reads as the general decoder's memory and re-plans to the same decisions, with the
recorded weights and with a changed one (the recording has a failure, a halt and a restart)."""

from __future__ import annotations

from server.maps.fast_frame import ArrayWatches
from server.maps.planner import plan_step
from server.recording import records, whatif
from server.recording.reader import RecordingReader
from server.recording.whatif_memory import memory_for
from server.world import Plan
from tests.replay.conftest import Recorded


def _decided(plan: Plan) -> tuple[object, ...]:
    return (plan.mode, plan.kicker, tuple(r._replace() for r in plan.robots))


def test_the_fast_decoder_gives_the_general_memory_and_plan(recorded: Recorded) -> None:
    with RecordingReader(recorded.path) as reader:
        ticks = list(reader.plans())
        checked = arrays = 0
        for rec in ticks:
            body = rec.plan.get("memory")
            world = records.world_from_body(rec.world["world"])
            general = records.memory_from_body(body)
            fast = memory_for(world, body)
            if general is None:
                assert fast is None
                continue
            assert fast is not None
            assert (fast.mode, fast.kicker, fast.t_ns) == (
                general.mode,
                general.kicker,
                general.t_ns,
            )
            assert fast.told == general.told
            assert fast.roles == general.roles
            if general.watches is None:  # after a restart: the general decoder's own memory
                assert fast == general
            else:
                assert fast.watches is not None
                arrays += isinstance(fast.watches, ArrayWatches)
                seen = {r.id for r in world.home}
                assert {i: fast.watches[i] for i in seen & general.watches.keys()} == {
                    i: w for i, w in general.watches.items() if i in seen
                }
            params = reader.params_at(int(rec.plan.get("params_rev", 0)))
            for weights in (params, params.updated({"kick_opponent_height": 300.0})):
                expected = plan_step(world, weights, general).plan
                got = whatif._replanned(world, weights, body, {})
                assert _decided(got) == _decided(expected), rec.seq
            checked += 1
    assert checked > 500
    assert arrays > 500  # the arrays were decoded straight, not by the general decoder

"""An in-process viewer of the stream (the 3D view): it gets the loop's ticks, and the loop
inspects the fields it asks for, only while it asks."""

from __future__ import annotations

import pytest

from server.console.clock import ManualClock
from server.console.loop import MatchLoop
from server.console.sim_source import SimSource, sim_radio
from server.console.stream import Broadcaster
from server.console.ticks import Tick
from server.maps.inspect import FieldKeyError, parse_field_key, select_grid


def test_a_listener_sees_every_tick_and_the_fields_it_wants() -> None:
    sim = SimSource()
    clock = ManualClock()
    hub = Broadcaster()
    loop = MatchLoop(sim, sim.calibration(), sim_radio(sim), sim=sim, clock=clock, publisher=hub)
    seen: list[Tick] = []
    listener = hub.listen(seen.append)

    def run(n: int) -> list[Tick]:
        out = []
        for _ in range(n):
            out.append(loop.tick())
            clock.advance(loop.period_ns)
        return out

    plain = run(40)
    assert [t.seq for t in seen] == [t.seq for t in plain]
    assert all(t.fields is None for t in plain)  # nobody asked: the planner does not inspect
    listener.want(("kick_to",))
    assert hub.wants_fields()
    wanted = run(5)
    assert all(t.fields is not None for t in wanted)
    last = seen[-1]
    assert (
        last.fields is not None and select_grid(last.fields, parse_field_key("kick_to")) is not None
    )
    with pytest.raises(FieldKeyError):
        listener.want(("no_such_field",))
    hub.unlisten(listener)
    assert not hub.wants_fields()
    after = run(3)
    assert all(t.fields is None for t in after) and seen[-1].seq == last.seq
    loop.stop()

"""A receiver that stops reading (a real pty nobody reads): the port stays open but writes time
out. The link must say so (not up, stalled, with a reason), clear the error once bytes flow again,
send HALT_ALL before plans after the stall, and close without waiting out a write timeout."""

from __future__ import annotations

import time

import pytest

from server.radio.link import SerialLink
from tests.faults.battery import FaultRecorder
from tests.radio.ptys import PtyEnd
from tests.radio.test_link import offer, wait_for

pytestmark = [pytest.mark.slow, pytest.mark.faults]


def _fill_until_stuck(link: SerialLink, timeout_s: float = 10.0) -> bool:
    """Offer plans until no frame has gone out for 1.5 s (longer than the 1 s write timeout)."""
    end = time.monotonic() + timeout_s
    sent, since = -1, time.monotonic()
    while time.monotonic() < end:
        offer(link, 0.1, rate_hz=400)
        now_sent = link.stats().frames_sent
        if now_sent != sent:
            sent, since = now_sent, time.monotonic()
        elif time.monotonic() - since > 1.5:
            return True
    return False


def test_a_stuck_receiver_is_reported_down_then_recovers_with_halt_first(
    faults: FaultRecorder,
) -> None:
    """A receiver that stops reading: link down with a reason, HALT_ALL first once it reads."""
    pty = PtyEnd(reading=False)
    link = SerialLink(pty.slave_path, baud=115200)
    try:
        assert link.wait_up(2.0)
        assert _fill_until_stuck(link), link.stats()
        stuck = link.stats()
        offer(link, 0.3)
        still = link.stats()
        # The receiver reads again: what was queued drains, then the link recovers.
        drained_ms = time.monotonic_ns() // 1_000_000
        pty.start_reading()
        assert wait_for(lambda: link.stats().link_up, 3.0)
        offer(link, 0.5)
        back = link.stats()
        frames = [f for _, f in pty.snapshot()]
    finally:
        link.close()
        pty.close()
    assert not stuck.link_up
    assert "timed out: the receiver is not taking bytes" in (stuck.last_error or "")
    assert stuck.stalled
    assert stuck.write_timeouts >= 1
    assert not still.link_up  # retries while stuck do not make it look up
    assert still.frames_sent == stuck.frames_sent or still.frames_sent - stuck.frames_sent < 3
    assert back.link_up and not back.stalled
    assert back.last_error is None  # cleared once bytes reached the wire again
    first_new = next(i for i, f in enumerate(frames) if not f.halt_all and f.t_ms >= drained_ms)
    assert any(f.halt_all for f in frames[:first_new]), "no HALT_ALL before the first new plan"
    faults.row("radio receiver stops reading (pty), then reads again", 1)


def test_closing_a_link_whose_receiver_is_stuck_does_not_wait_out_the_write_timeout() -> None:
    """close() gives its thread 0.3 s; a stalled link must be done by then (its write timeout
    is 1 s)."""
    pty = PtyEnd(reading=False)
    link = SerialLink(pty.slave_path, baud=115200)
    try:
        assert link.wait_up(2.0)
        assert _fill_until_stuck(link)
        link.close(timeout_s=0.3)
        finished = not link._thread.is_alive()
    finally:
        link.close()
        pty.close()
    assert finished

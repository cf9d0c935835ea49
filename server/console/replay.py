"""A replay session (``WS /ws/replay``): a cursor over a recording or the live backlog, driven by
``play``, ``pause``, ``seek``, ``speed`` and ``step``, sending the tick under the cursor in the
live stream's own frame format, so the dashboard's one renderer draws both.

The session is a plain object with an injected clock; the route only moves bytes. Playing moves
the cursor by wall time times the speed (1/16x to 16x) and sends the newest tick at or before it,
so a fast replay skips ticks rather than queueing them (latest wins, as live). Stretches where
the match clock stood still (paused, or the simulator holding for a kick-off) are skipped while
playing, unless the client turns that off.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from typing import Any, Protocol

from server.console.ticks import LoopEvent, RunState, Tick
from server.console.wire import encode_tick
from server.maps.inspect import parse_field_key
from server.maps.planner import FieldId, Wanted, plan_step

MIN_SPEED = 1 / 16
MAX_SPEED = 16.0
SKIP_SCAN_TICKS = 240
"""How far one step of playing looks ahead for the clock to run again (4 s of a 60 Hz match)."""


class FrameSource(Protocol):
    @property
    def start_ns(self) -> int: ...
    @property
    def end_ns(self) -> int: ...
    def tick_at(self, t_ns: int) -> Tick | None: ...
    def tick_after(self, t_ns: int) -> Tick | None: ...
    def tick_before(self, t_ns: int) -> Tick | None: ...
    def events(self) -> list[LoopEvent]: ...


class ReplayError(ValueError):
    """A request the session cannot follow; the message says why."""


def clock_stopped(tick: Tick) -> bool:
    if tick.state is RunState.PAUSED:
        return True
    return tick.sim is not None and (tick.sim.paused or tick.sim.holding)


def with_fields(tick: Tick, wanted: Wanted = True) -> Tick:
    """The tick with the working fields the live loop had for it (those ``wanted`` names): the
    planner's inspection is a pure function of the world, the weights and the memory going into
    the tick, recomputed here bit for bit by the call the loop makes, and only for the fields
    a viewer looks at (each costs tens of microseconds)."""
    if tick.fields is not None or tick.plan is None or not tick.coordination or not wanted:
        return tick
    fields = plan_step(tick.world, tick.params, tick.memory, inspect=wanted).fields
    return dataclasses.replace(tick, fields=fields)


def _integer(request: dict[str, Any], key: str) -> int:
    value = request.get(key)
    if isinstance(value, bool) or not isinstance(value, int):
        raise ReplayError(f"{key}: expected an integer, got {value!r}"[:120])
    return value


class ReplaySession:
    def __init__(self, source: FrameSource, *, clock_ns: Callable[[], int] = time.monotonic_ns):
        self.source = source
        self.clock_ns = clock_ns
        self.cursor_ns = source.start_ns
        self.playing = False
        self.speed = 1.0
        self.skip_stopped = True
        self._keys: tuple[str, ...] = ()
        self._field_ids: frozenset[FieldId] = frozenset()
        self.sent_seq: int | None = None
        self._wall_ns: int | None = None
        self.ended = False

    @property
    def keys(self) -> tuple[str, ...]:
        """The field keys this client subscribed to (checked by ``accept_keys``)."""
        return self._keys

    @keys.setter
    def keys(self, keys: tuple[str, ...]) -> None:
        self._keys = keys
        self._field_ids = frozenset(parse_field_key(key).field_id for key in keys)

    # --- requests ----------------------------------------------------------------------------

    def handle(self, request: dict[str, Any]) -> None:
        """Apply one ``{"op": ...}`` request; ReplayError for one that cannot be."""
        op = request.get("op")
        if op == "play":
            if self.speed > 0 and self.cursor_ns >= self.source.end_ns:
                self.cursor_ns = self.source.start_ns  # play again from the start
            if self.speed < 0 and self.cursor_ns <= self.source.start_ns:
                self.cursor_ns = self.source.end_ns
            self.playing, self.ended = True, False
            self._wall_ns = self.clock_ns()
        elif op == "pause":
            self.playing = False
        elif op == "seek":
            t_ns = _integer(request, "t_ns")
            self.cursor_ns = min(max(t_ns, self.source.start_ns), self.source.end_ns)
            self.sent_seq, self.ended = None, False
        elif op == "speed":
            speed = request.get("speed")
            if isinstance(speed, bool) or not isinstance(speed, int | float):
                raise ReplayError(f"speed: expected a number, got {speed!r}"[:120])
            if not MIN_SPEED <= abs(speed) <= MAX_SPEED:
                raise ReplayError(f"speed: {speed} is outside 1/16 to 16 (negative: backwards)")
            self.speed = float(speed)
        elif op == "step":
            self._step(request.get("frames", 1))
        elif op == "skip_stopped":
            self.skip_stopped = bool(request.get("on", True))
        else:
            raise ReplayError(
                f"op: expected play, pause, seek, speed, step or skip_stopped, got {op!r}"[:120]
            )

    def _step(self, frames: object) -> None:
        if isinstance(frames, bool) or not isinstance(frames, int) or not -600 <= frames <= 600:
            raise ReplayError(f"frames: expected an integer in [-600, 600], got {frames!r}"[:120])
        self.playing = False
        here = self.source.tick_at(self.cursor_ns)
        t_ns = self.cursor_ns if here is None else here.t_ns
        for _ in range(abs(frames)):
            nxt = self.source.tick_after(t_ns) if frames > 0 else self.source.tick_before(t_ns)
            if nxt is None:
                break
            t_ns = nxt.t_ns
        self.cursor_ns = t_ns
        self.sent_seq = None

    # --- playing -----------------------------------------------------------------------------

    def advance(self) -> Tick | None:
        """Move the cursor by the wall time since the last call; the tick to send, if new."""
        now = self.clock_ns()
        if self.playing:
            last = self._wall_ns if self._wall_ns is not None else now
            self.cursor_ns += round((now - last) * self.speed)
            if self.cursor_ns >= self.source.end_ns:
                self.cursor_ns, self.playing, self.ended = self.source.end_ns, False, True
            elif self.cursor_ns <= self.source.start_ns:
                self.cursor_ns, self.playing, self.ended = self.source.start_ns, False, True
        self._wall_ns = now
        tick = self.source.tick_at(self.cursor_ns)
        forward = self.speed > 0
        if (
            tick is not None
            and self.playing
            and forward
            and self.skip_stopped
            and clock_stopped(tick)
        ):
            tick = self._skip(tick)
        if tick is None or tick.seq == self.sent_seq:
            return None
        self.sent_seq = tick.seq
        return tick

    def _skip(self, tick: Tick) -> Tick:
        """The first tick ahead where the clock runs (looking a bounded way ahead per call)."""
        t = tick
        for _ in range(SKIP_SCAN_TICKS):
            nxt = self.source.tick_after(t.t_ns)
            if nxt is None:
                break
            t = nxt
            if not clock_stopped(t):
                break
        self.cursor_ns = max(self.cursor_ns, t.t_ns)
        return t

    def frame(self, tick: Tick) -> bytes:
        """The live stream's frame for this tick and this client's field subscriptions."""
        if self._keys:
            tick = with_fields(tick, self._field_ids)
        return encode_tick(tick, frozenset(self.keys)).message(self.keys)

    def status(self) -> dict[str, Any]:
        return {
            "type": "replay",
            "t_ns": self.cursor_ns,
            "start_ns": self.source.start_ns,
            "end_ns": self.source.end_ns,
            "playing": self.playing,
            "speed": self.speed,
            "skip_stopped": self.skip_stopped,
            "ended": self.ended,
        }

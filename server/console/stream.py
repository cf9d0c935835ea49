"""The live stream (``WS /ws/live``): one encoding per tick for every client, latest wins.

Each tick is encoded once (``server.console.wire``) and shared by every client with the same
subscriptions. Each client has a one-frame slot (it sends the newest frame when it is ready), so a
slow client gets fewer frames and never grows a queue, as viser's message buffer keeps only the
newest update.
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections.abc import Callable
from dataclasses import dataclass

from server.console.ticks import Tick
from server.console.wire import Encoded, encode_tick
from server.maps.inspect import FieldKeyError, parse_field_key
from server.maps.planner import FieldId

MAX_SUBSCRIPTIONS = 8
"""Field keys one client may hold."""
MAX_WORKING_FIELDS = 8
"""Distinct working fields (``kick_to``, ``attack_goto/3``, ...) inspected for all viewers
together, enough for the dashboard's six overlays and the 3D view's one: each costs the loop one
reference computation a tick (tens of microseconds), so the total is bounded, not the count of
viewers. A key of a field already inspected costs nothing."""


def accept_keys(keys: list[object]) -> tuple[list[str], dict[str, str]]:
    """A client's requested field keys (live or replay): (accepted, {rejected key: why}), at
    most ``MAX_SUBSCRIPTIONS`` of them."""
    accepted: list[str] = []
    rejected: dict[str, str] = {}
    for raw in keys[:64]:  # a bound on the work one message can ask for
        try:
            key = str(parse_field_key(raw))
        except FieldKeyError as error:
            rejected[str(raw)[:60]] = str(error)
            continue
        if len(accepted) >= MAX_SUBSCRIPTIONS:
            rejected[key] = f"at most {MAX_SUBSCRIPTIONS} fields per client"
        elif key not in accepted:
            accepted.append(key)
    return accepted, rejected


class Client:
    """One viewer's latest-wins slot: ``next`` waits for a frame newer than the last one sent."""

    def __init__(self, hub: Broadcaster) -> None:
        self.hub = hub
        self.keys: tuple[str, ...] = ()
        self.sent_seq = -1
        self.frames_sent = 0
        self.wake = asyncio.Event()

    async def next(self) -> bytes:
        while True:
            latest = self.hub.latest
            if latest is not None and latest.seq != self.sent_seq:
                self.sent_seq = latest.seq
                self.frames_sent += 1
                return latest.message(self.keys)
            self.wake.clear()
            await self.wake.wait()


class Broadcaster:
    """Hands each tick to every client: encoded in the loop's thread, woken in the event loop's."""

    def __init__(self) -> None:
        self.latest: Encoded | None = None
        self.clients: set[Client] = set()
        self._keys: frozenset[str] = frozenset()
        self._field_ids: frozenset[FieldId] = frozenset()
        self._listeners: list[Listener] = []
        self._aio: asyncio.AbstractEventLoop | None = None
        self._lock = threading.Lock()

    def attach(self, aio: asyncio.AbstractEventLoop) -> None:
        self._aio = aio

    # called from the match loop's thread
    def publish(self, tick: Tick) -> None:
        self.latest = encode_tick(tick, self._keys)
        for listener in self._listeners:
            listener.on_tick(tick)
        aio = self._aio
        if aio is not None and self.clients and not aio.is_closed():
            # The event loop may close between the check and the call (at shutdown).
            with contextlib.suppress(RuntimeError):
                aio.call_soon_threadsafe(self._wake_all)

    def wants_fields(self) -> bool:
        return bool(self._keys)

    def wanted_fields(self) -> frozenset[FieldId]:
        """The working fields some viewer looks at: the only ones the planner inspects."""
        return self._field_ids

    def lag(self) -> tuple[int, int]:
        """(clients, clients more than 2 frames behind the newest); call in the event loop."""
        latest = self.latest
        if latest is None:
            return len(self.clients), 0
        behind = sum(1 for c in self.clients if latest.seq - c.sent_seq > 2)
        return len(self.clients), behind

    # called in the event loop
    def _wake_all(self) -> None:
        for client in self.clients:
            client.wake.set()

    def join(self) -> Client:
        client = Client(self)
        self.clients.add(client)
        return client

    def leave(self, client: Client) -> None:
        self.clients.discard(client)
        self._refresh_keys()

    def subscribe(self, client: Client, keys: list[object]) -> tuple[list[str], dict[str, str]]:
        """Replace a client's subscriptions; returns (accepted keys, {rejected key: why})."""
        accepted: list[str] = []
        rejected: dict[str, str] = {}
        # The working fields the others hold: this client may share them, or add new ones up to
        # the total.
        others = [c.keys for c in self.clients if c is not client]
        held = {
            parse_field_key(k).field_id
            for keys_held in (*others, *(listener.keys for listener in self._listeners))
            for k in keys_held
        }
        for raw in keys[:64]:  # a bound on the work one message can ask for
            try:
                parsed = parse_field_key(raw)
            except FieldKeyError as error:
                rejected[str(raw)[:60]] = str(error)
                continue
            key = str(parsed)
            if key in accepted:
                continue
            if len(accepted) >= MAX_SUBSCRIPTIONS:
                rejected[key] = f"at most {MAX_SUBSCRIPTIONS} fields per client"
            elif parsed.field_id not in held and len(held) >= MAX_WORKING_FIELDS:
                rejected[key] = (
                    f"the console inspects at most {MAX_WORKING_FIELDS} working fields at once "
                    f"for all viewers ({', '.join(sorted(_name(f) for f in held))}); ask for one "
                    "of those or try later"
                )
            else:
                held.add(parsed.field_id)
                accepted.append(key)
        client.keys = tuple(accepted)
        self._refresh_keys()
        return accepted, rejected

    def _refresh_keys(self) -> None:
        with self._lock:
            keys = {k for c in self.clients for k in c.keys}
            keys.update(k for listener in self._listeners for k in listener.keys)
            self._keys = frozenset(keys)
            self._field_ids = frozenset(parse_field_key(k).field_id for k in keys)

    def listen(self, on_tick: Callable[[Tick], None]) -> Listener:
        """An in-process viewer (the 3D view): ``on_tick`` gets every tick in the loop's thread,
        with the fields of its keys (``Listener.want``) inspected; it must only hand it on."""
        listener = Listener(self, on_tick)
        self._listeners = [*self._listeners, listener]
        return listener

    def unlisten(self, listener: Listener) -> None:
        self._listeners = [item for item in self._listeners if item is not listener]
        self._refresh_keys()


def _name(field_id: FieldId) -> str:
    kind, robot = field_id
    return kind if robot is None else f"{kind}/{robot}"


@dataclass
class Listener:
    """An in-process viewer of the stream: the ticks themselves, no encoded frames."""

    hub: Broadcaster
    on_tick: Callable[[Tick], None]
    keys: tuple[str, ...] = ()

    def want(self, keys: tuple[str, ...]) -> None:
        """The fields this viewer shows (none: the planner is not asked for them)."""
        parsed = tuple(str(parse_field_key(key)) for key in keys)
        if parsed != self.keys:
            self.keys = parsed
            self.hub._refresh_keys()

"""The serial radio link: newest plan only, paced to the baud rate, surviving a lost port.

A thin pyserial adapter (a device path or any pyserial URL: socket://, loop://, rfc2217://). One
sender thread owns the port; the console loop only offers plans, so a slow or dead radio never
stalls the loop. Pacing by wire time keeps the OS buffer empty: a frame leaves when the previous
one has gone, carrying the newest plan (DESIGN.md §5: stale frames are dropped, never queued).
"""

from __future__ import annotations

import contextlib
import select
import threading
import time
from collections.abc import Callable
from typing import Any

import serial

from server.radio.frame import RadioFrame, encode, frame_from_plan, halt_frame, halted
from server.radio.stats import RadioStats, StatsRecorder
from server.world import Plan, WorldState

NS_PER_MS = 1_000_000
BITS_PER_BYTE = 10  # 8N1: start bit, 8 data bits, stop bit
STALL_RETRY_S = 0.1
"""While the receiver takes no bytes, how often HALT_ALL is tried again (plans are dropped)."""
STALLED_WRITE_TIMEOUT_S = 0.05
"""A stalled port's write timeout, so neither a retry nor the last HALT_ALL at close blocks."""
PortFactory = Callable[[str, int], Any]
"""Opens a port (url, baud) and returns a pyserial-like object (write, close)."""


def open_port(url: str, baud: int, *, read_timeout_s: float = 0.1) -> Any:
    """A pyserial port for a device path or URL; raises serial.SerialException or ValueError."""
    # The write timeout bounds a port stuck by flow control; a frame takes ~0.1 s at 9600 baud.
    return serial.serial_for_url(
        url, baudrate=baud, timeout=read_timeout_s, write_timeout=max(1.0, 4000 * 10 / baud)
    )


def read_chunk(port: Any) -> bytes:
    """The bytes waiting on ``port`` (blocking up to its timeout for the first one).

    pyserial 3.5's ``read(n)`` discards bytes it already had when the port drops mid-read, so
    ask only for what is waiting.
    """
    return bytes(port.read(max(1, port.in_waiting)))


def wire_time_ns(n_bytes: int, baud: int) -> int:
    return n_bytes * BITS_PER_BYTE * 1_000_000_000 // baud


class SerialLink:
    """A radio link on a serial port, with its own sender thread (started by the constructor).

    On a lost port the link is marked down and reopened with backoff (at most ``max_backoff_s``
    between tries); after reopening it sends HALT_ALL frames before any plan, because robots may
    have been driving on stale commands. ``halt`` and ``close`` send HALT_ALL too.
    """

    def __init__(
        self,
        url: str,
        *,
        baud: int = 115200,
        halt_repeats: int = 2,
        min_backoff_s: float = 0.05,
        max_backoff_s: float = 0.5,
        clock_ns: Callable[[], int] = time.monotonic_ns,
        port_factory: PortFactory = open_port,
    ) -> None:
        if isinstance(baud, bool) or not isinstance(baud, int) or baud <= 0:
            raise ValueError(f"baud must be a positive integer, got {baud!r}")
        if halt_repeats < 1:
            raise ValueError(f"halt_repeats must be at least 1, got {halt_repeats}")
        if not 0 < min_backoff_s <= max_backoff_s:
            raise ValueError("backoff must satisfy 0 < min_backoff_s <= max_backoff_s")
        self.url = url
        self.baud = baud
        self._halt_repeats = halt_repeats
        self._min_backoff_s = min_backoff_s
        self._max_backoff_s = max_backoff_s
        self._clock_ns = clock_ns
        self._factory = port_factory
        self._stats = StatsRecorder(url, clock_ns=clock_ns)
        self._cond = threading.Condition()
        self._pending: tuple[Plan, WorldState] | None = None
        self._halt_pending = False
        self._closing = False
        self._up = threading.Event()
        # Touched only by the sender thread:
        self._seq = 0
        self._last: RadioFrame | None = None
        self._next_free_ns = 0
        self._stalled = False
        self._write_timeout_s: float | None = None
        self._thread = threading.Thread(target=self._run, name=f"radio {url}", daemon=True)
        self._thread.start()

    # --- the loop's side ------------------------------------------------------------------------

    def send(self, plan: Plan, world: WorldState) -> None:
        with self._cond:
            if self._closing:
                return
            if self._pending is not None:
                self._stats.dropped_stale()
            self._pending = (plan, world)
            self._cond.notify()

    def halt(self) -> None:
        with self._cond:
            self._pending = None
            self._halt_pending = True
            self._cond.notify()

    def stats(self) -> RadioStats:
        return self._stats.snapshot()

    def written(self) -> bytes:
        """Nothing: the bytes go out in the writer's thread, and the recorder records the frame
        the loop offered instead."""
        return b""

    def wait_up(self, timeout_s: float) -> bool:
        """Whether the port opened within ``timeout_s`` (at least once)."""
        return self._up.wait(timeout_s)

    def close(self, timeout_s: float = 3.0) -> None:
        with self._cond:
            self._closing = True
            self._cond.notify()
        self._thread.join(timeout_s)
        self._stats.link_down("closed")

    def __enter__(self) -> SerialLink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- the sender thread ----------------------------------------------------------------------

    def _run(self) -> None:
        while True:
            try:
                self._serve()
                return
            except Exception as error:  # a bug must not leave the robots without a radio
                self._stats.link_down(f"radio sender restarted after {error!r}")
                time.sleep(0.1)

    def _serve(self) -> None:
        port: Any = None
        backoff_s = self._min_backoff_s
        # Survives a restart of this loop, so a restarted sender still halts the robots first.
        opened_before = self._up.is_set()
        while True:
            if port is None:
                with self._cond:
                    if self._closing:
                        return
                try:
                    port = self._factory(self.url, self.baud)
                except (OSError, ValueError) as error:  # SerialException is an OSError
                    self._stats.link_down(f"cannot open {self.url}: {error}")
                    with self._cond:
                        self._cond.wait_for(lambda: self._closing, timeout=backoff_s)
                    backoff_s = min(2 * backoff_s, self._max_backoff_s)
                    continue
                backoff_s = self._min_backoff_s
                self._stats.link_up(reconnect=opened_before)
                self._up.set()
                if opened_before:
                    # A leading 0x00 ends any half frame a robot kept from before the loss.
                    port = self._write(port, self._halts(), lead=b"\x00")
                    continue
                opened_before = True
            if self._stalled:
                port = self._retry_stalled(port)
                if port is None or self._stalled:
                    continue
            self._wait_wire_free()
            with self._cond:
                self._cond.wait_for(
                    lambda: self._pending is not None or self._halt_pending or self._closing,
                    timeout=0.2,
                )
                closing, halt, item = self._closing, self._halt_pending, self._pending
                self._halt_pending = False
                if not halt and not closing:
                    self._pending = None
            if closing or halt:
                port = self._write(port, self._halts())
                if closing:
                    self._close_port(port)
                    return
            elif item is not None:
                plan, world = item
                try:
                    frame = frame_from_plan(
                        plan, world, seq=self._seq, t_ms=world.t_ns // NS_PER_MS
                    )
                except (ValueError, KeyError, TypeError) as error:
                    self._stats.bad_plan(f"plan not sent: {error}")
                    continue
                port = self._write(port, [frame])

    def _retry_stalled(self, port: Any) -> Any:
        """Wait a little, then HALT_ALL (the robots drove on stale commands meanwhile); on close,
        the last HALT_ALL is tried once and the port closed, never waiting out a full timeout."""
        with self._cond:
            self._cond.wait_for(lambda: self._closing, timeout=STALL_RETRY_S)
            closing = self._closing
            self._halt_pending = False  # these halts are it
        if not closing and not _writable(port):
            return port  # still full: do not spin in pyserial's write until its timeout
        # A leading 0x00 ends the half frame the timed-out write left at the receiver.
        port = self._write(port, self._halts(), lead=b"\x00")
        if closing:
            self._close_port(port)
            return None
        return port

    def _halts(self) -> list[RadioFrame]:
        frames = []
        for index in range(self._halt_repeats):
            seq = (self._seq + index) % 0x10000
            if self._last is None:
                frames.append(halt_frame(seq=seq, t_ms=self._clock_ns() // NS_PER_MS))
            else:
                frames.append(halted(self._last, seq=seq))
        return frames

    def _wait_wire_free(self) -> None:
        delay_ns = self._next_free_ns - self._clock_ns()
        if delay_ns > 0:
            time.sleep(delay_ns / 1e9)

    def _write(self, port: Any, frames: list[RadioFrame], lead: bytes = b"") -> Any:
        """Write frames paced to the baud rate; on failure close the port and return None."""
        for index, frame in enumerate(frames):
            wire = (lead if index == 0 else b"") + encode(frame)
            self._wait_wire_free()
            try:
                written = port.write(wire)
                if written is not None and written != len(wire):
                    raise serial.SerialException(f"short write: {written} of {len(wire)} bytes")
            except serial.SerialTimeoutException:
                self._stall(port)
                return port
            except (OSError, ValueError) as error:
                self._stats.write_error(f"write to {self.url} failed: {error}")
                self._close_port(port)
                return None
            if self._stalled:
                self._unstall(port)
            self._seq = (self._seq + 1) % 0x10000
            self._last = frame
            now_ns = self._clock_ns()
            self._next_free_ns = max(now_ns, self._next_free_ns) + wire_time_ns(
                len(wire), self.baud
            )
            self._stats.sent(len(wire), halt=frame.halt_all)
        return port

    def _stall(self, port: Any) -> None:
        """The port is open but its write timed out: nothing takes the bytes."""
        if not self._stalled:
            self._stalled = True
            self._write_timeout_s = getattr(port, "write_timeout", None)
        _set_write_timeout(port, STALLED_WRITE_TIMEOUT_S)
        self._stats.write_stalled(
            f"write to {self.url} timed out: the receiver is not taking bytes"
        )

    def _unstall(self, port: Any) -> None:
        self._stalled = False
        _set_write_timeout(port, self._write_timeout_s)

    @staticmethod
    def _close_port(port: Any) -> None:
        # A port that is already gone (or was never opened) has nothing left to release.
        if port is not None:
            with contextlib.suppress(OSError, ValueError):
                port.close()


def _writable(port: Any) -> bool:
    """Whether the port's buffer takes bytes now (ports without a file descriptor: assume so)."""
    try:
        fd = port.fileno()
    except (AttributeError, OSError, ValueError):
        return True
    return bool(select.select([], [fd], [], 0)[1])


def _set_write_timeout(port: Any, timeout_s: float | None) -> None:
    # pyserial reconfigures the port; a port without the setting (a test double) keeps its own.
    with contextlib.suppress(AttributeError, ValueError, OSError):
        port.write_timeout = timeout_s

"""An in-process radio: real v1 frame bytes handed to the simulator's firmware, no port.

Same interface as the serial link (server.radio.interface.RadioLink), so every simulated match
exercises the real codec. With a ``deliver`` sink each frame goes to the far end as it is
written (the simulated robots receive it at once); without one, the bytes wait for ``read``.
``impair`` models a noisy radio (byte drops, bit errors) for tests.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable

import numpy as np

from server.radio.frame import RadioFrame, encode, frame_from_plan, halt_frame, halted
from server.radio.stats import RadioStats, StatsRecorder
from server.world import Plan, WorldState

NS_PER_MS = 1_000_000


def impair(
    data: bytes, rng: np.random.Generator, *, byte_drop_p: float = 0.0, bit_error_p: float = 0.0
) -> bytes:
    """``data`` as a noisy radio delivers it: each byte lost with ``byte_drop_p``, each surviving
    bit flipped with ``bit_error_p``."""
    for name, p in (("byte_drop_p", byte_drop_p), ("bit_error_p", bit_error_p)):
        if not 0.0 <= p <= 1.0:
            raise ValueError(f"{name} must be a probability in [0, 1], got {p}")
    arr = np.frombuffer(data, dtype=np.uint8)
    if byte_drop_p > 0.0:
        arr = arr[rng.random(arr.size) >= byte_drop_p]
    if bit_error_p > 0.0 and arr.size:
        bits = np.unpackbits(arr)
        bits ^= (rng.random(bits.size) < bit_error_p).astype(np.uint8)
        arr = np.packbits(bits)
    return arr.tobytes()


class PipeLink:
    """A radio link whose far end is in this process.

    With ``deliver``, every frame is handed to it as it is written, in order (a HALT from any
    thread reaches the robots at once). Without, ``read`` gives the bytes on the air, and the
    pipe holds at most ``capacity_frames`` unread frames; older ones are dropped and counted as
    stale (latest wins, as on a slow serial link).
    """

    def __init__(
        self,
        *,
        capacity_frames: int = 4,
        clock_ns: Callable[[], int] = time.monotonic_ns,
        impairment: tuple[np.random.Generator, float, float] | None = None,
        deliver: Callable[[bytes], None] | None = None,
    ) -> None:
        """``impairment`` is (rng, byte_drop_p, bit_error_p), applied as the bytes leave."""
        if capacity_frames < 1:
            raise ValueError(f"capacity_frames must be at least 1, got {capacity_frames}")
        self._frames: deque[bytes] = deque()
        self._capacity = capacity_frames
        self._impairment = impairment
        self._deliver = deliver
        self._written: deque[bytes] = deque(maxlen=capacity_frames)
        self._lock = threading.Lock()
        self._seq = 0
        self._last: RadioFrame | None = None
        self._closed = False
        self._stats = StatsRecorder("sim", clock_ns=clock_ns)
        self._stats.link_up(reconnect=False)

    def send(self, plan: Plan, world: WorldState) -> None:
        with self._lock:
            if self._closed:
                return
            frame = frame_from_plan(plan, world, seq=self._seq, t_ms=world.t_ns // NS_PER_MS)
            self._push(frame, halt=False)

    def halt(self) -> None:
        with self._lock:
            if not self._closed:
                self._push(self._halt_frame(), halt=True)

    def close(self) -> None:
        with self._lock:
            if not self._closed:
                self._push(self._halt_frame(), halt=True)
                self._closed = True
                self._stats.link_down("closed")

    def stats(self) -> RadioStats:
        return self._stats.snapshot()

    def read(self) -> bytes:
        """Every byte sent since the last read (the robots' receiver side, without ``deliver``)."""
        with self._lock:
            data = b"".join(self._frames)
            self._frames.clear()
        return self._impaired(data)

    def written(self) -> bytes:
        """The bytes delivered to the far end since the last call (the newest frames when
        nobody asks for a while); without ``deliver``, nothing: they wait for ``read``."""
        with self._lock:
            data = b"".join(self._written)
            self._written.clear()
        return data

    def _impaired(self, data: bytes) -> bytes:
        if self._impairment is not None and data:
            rng, byte_drop_p, bit_error_p = self._impairment
            data = impair(data, rng, byte_drop_p=byte_drop_p, bit_error_p=bit_error_p)
        return data

    def _halt_frame(self) -> RadioFrame:
        if self._last is None:
            return halt_frame(seq=self._seq, t_ms=0)
        return halted(self._last, seq=self._seq)

    def _push(self, frame: RadioFrame, *, halt: bool) -> None:
        wire = encode(frame)
        self._seq = (self._seq + 1) % 0x10000
        self._last = frame
        self._stats.sent(len(wire), halt=halt)
        if self._deliver is not None:
            # Under the pipe's lock, so frames from two threads reach the robots in order.
            air = self._impaired(wire)
            self._deliver(air)
            self._written.append(air)
            return
        if len(self._frames) >= self._capacity:
            self._frames.popleft()
            self._stats.dropped_stale()
        self._frames.append(wire)

"""A real pseudo-terminal pair with a reader thread on the master: the far end of a serial cable."""

from __future__ import annotations

import contextlib
import os
import select
import threading
import time
import tty

from server.radio.decoder import FrameDecoder
from server.radio.frame import RadioFrame


class PtyEnd:
    """Opens a pty pair; records every byte written to the slave, with its arrival time."""

    def __init__(self, *, reading: bool = True) -> None:
        """``reading=False``: nobody reads the master until ``start_reading`` (a stuck receiver,
        whose kernel buffer of about 16 KB fills and then takes no more bytes)."""
        self.master_fd, self.slave_fd = os.openpty()
        tty.setraw(self.slave_fd)
        self.slave_path = os.ttyname(self.slave_fd)
        self.decoder = FrameDecoder()
        self.frames: list[tuple[int, RadioFrame]] = []
        """(arrival monotonic ns, frame) for every valid frame."""
        self.first_byte_ns: int | None = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._read, daemon=True)
        if reading:
            self._thread.start()

    def start_reading(self) -> None:
        self._thread.start()

    def _read(self) -> None:
        while not self._stop.is_set():
            ready, _, _ = select.select([self.master_fd], [], [], 0.02)
            if not ready:
                continue
            try:
                data = os.read(self.master_fd, 4096)
            except OSError:  # EIO while no one holds the slave open
                time.sleep(0.005)
                continue
            now_ns = time.monotonic_ns()
            with self._lock:
                if self.first_byte_ns is None and data:
                    self.first_byte_ns = now_ns
                self.frames += [(now_ns, frame) for frame in self.decoder.feed(data)]

    def snapshot(self) -> list[tuple[int, RadioFrame]]:
        with self._lock:
            return list(self.frames)

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(1.0)
        for fd in (self.master_fd, self.slave_fd):
            with contextlib.suppress(OSError):
                os.close(fd)

"""The robots' side of radio frame v1: a streaming decoder that turns bytes into valid frames.

It splits on 0x00 and checks COBS and CRC with the codec in ``server.radio.frame``; a corrupt or
partial frame costs only itself, and nothing here ever raises (a robot's loop must go on).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from server.radio.frame import MAX_BODY_BYTES, CrcError, FrameError, RadioFrame, decode_body


@dataclass(frozen=True, slots=True)
class DecoderCounts:
    frames_ok: int
    crc_errors: int
    malformed: int
    """Bodies that are not v1 frames: bad COBS, wrong length or version, oversized, ..."""
    seq_gaps: int
    """Times a valid frame's seq was not the previous one plus 1 (mod 65536)."""
    frames_missed: int
    """Frames the gaps skipped over (forward gaps only)."""


class FrameDecoder:
    """Bytes in, valid frames out: splits on 0x00, checks COBS and CRC, never raises.

    A corrupt or partial frame costs only itself: the decoder resynchronises on the next 0x00.
    Empty bodies (two 0x00 in a row) are idle fill and are skipped without counting.
    """

    def __init__(self, max_body_bytes: int = MAX_BODY_BYTES) -> None:
        self._max_body_bytes = max_body_bytes
        self._buffer = bytearray()
        self._overflowed = False
        self._last_seq: int | None = None
        self.frames_ok = 0
        self.crc_errors = 0
        self.malformed = 0
        self.seq_gaps = 0
        self.frames_missed = 0
        self.last_error: str | None = None

    def counts(self) -> DecoderCounts:
        return DecoderCounts(
            self.frames_ok, self.crc_errors, self.malformed, self.seq_gaps, self.frames_missed
        )

    def feed(self, data: bytes | bytearray) -> list[RadioFrame]:
        """The frames completed by ``data``, in order; errors only update the counters."""
        return [item for item in self.feed_results(data) if isinstance(item, RadioFrame)]

    def feed_results(self, data: bytes | bytearray) -> list[RadioFrame | FrameError]:
        """Like ``feed`` but also returns each rejected body's error, for diagnostics."""
        results: list[RadioFrame | FrameError] = []
        start = 0
        while True:
            zero = data.find(0, start)
            if zero < 0:
                self._absorb(data[start:], results)
                return results
            if self._overflowed:
                self._overflowed = False
            else:
                self._buffer += data[start:zero]
                if len(self._buffer) > self._max_body_bytes:
                    results.append(self._reject(f"frame too long: {len(self._buffer)} bytes"))
                elif self._buffer:
                    results.append(self._decode(bytes(self._buffer)))
            self._buffer.clear()
            start = zero + 1

    def _absorb(self, tail: bytes | bytearray, results: list[RadioFrame | FrameError]) -> None:
        if self._overflowed:
            return
        self._buffer += tail
        if len(self._buffer) > self._max_body_bytes:
            # Keep no more than one frame's worth of garbage; skip to the next delimiter.
            results.append(self._reject(f"no 0x00 delimiter within {self._max_body_bytes} bytes"))
            self._buffer.clear()
            self._overflowed = True

    def _reject(self, error: FrameError | str) -> FrameError:
        if isinstance(error, str):
            error = FrameError(error)
        if isinstance(error, CrcError):
            self.crc_errors += 1
        else:
            self.malformed += 1
        self.last_error = str(error)
        return error

    def _decode(self, body: bytes) -> RadioFrame | FrameError:
        try:
            frame = decode_body(body)
        except FrameError as error:
            return self._reject(error)
        except (ValueError, struct.error) as error:  # a bug here must not stop a robot's loop
            return self._reject(f"undecodable frame: {error}")
        self.frames_ok += 1
        if self._last_seq is not None:
            delta = (frame.seq - self._last_seq) % 0x10000
            if delta != 1:
                self.seq_gaps += 1
                if 1 < delta < 0x8000:
                    self.frames_missed += delta - 1
        self._last_seq = frame.seq
        return frame

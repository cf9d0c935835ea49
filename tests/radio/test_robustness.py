"""The streaming decoder against garbage, bit flips, bursts, truncation and a lossy link."""

from __future__ import annotations

import numpy as np
import pytest

from server.radio.decoder import FrameDecoder
from server.radio.frame import MAX_BODY_BYTES, FrameError, RadioFrame, RobotEntry, decode, encode
from server.radio.pipe import impair
from server.world import Command
from tests.radio.golden_frames import GOLDEN_DIR, MATCH_5V5

pytestmark = pytest.mark.faults


def _random_frame(rng: np.random.Generator, seq: int) -> RadioFrame:
    n = int(rng.integers(0, 6))
    robots = tuple(
        RobotEntry(
            i,
            Command(rng.choice(["halt", "goto", "kick"])),
            *(int(v) for v in rng.integers(-1500, 1500, size=2)),
            int(rng.integers(-3142, 3142)),
            *(int(v) for v in rng.integers(-1500, 1500, size=2)),
        )
        for i in range(n)
    )
    ball = None if rng.random() < 0.1 else tuple(int(v) for v in rng.integers(-1400, 1400, 2))
    return RadioFrame(
        seq=seq % 65536,
        t_ms=int(rng.integers(0, 2**32)),
        halt_all=bool(rng.random() < 0.05),
        ball_mm=ball,  # type: ignore[arg-type]
        robots=robots,
        opponents_mm=tuple(
            (int(x), int(y))
            for x, y in rng.integers(-1500, 1500, size=(int(rng.integers(0, 6)), 2))
        ),
    )


def _feed_in_chunks(
    decoder: FrameDecoder, data: bytes, rng: np.random.Generator
) -> list[RadioFrame]:
    frames: list[RadioFrame] = []
    start = 0
    while start < len(data):
        size = int(rng.integers(1, 200))
        frames += decoder.feed(data[start : start + size])
        start += size
    return frames


def test_random_bytes_never_raise_and_never_yield_a_frame() -> None:
    rng = np.random.default_rng(1)
    decoder = FrameDecoder()
    accepted = 0
    for _ in range(2000):
        data = rng.integers(0, 256, size=int(rng.integers(0, 400)), dtype=np.uint8).tobytes()
        # Few zeros in uniform bytes: make some strings delimiter-rich as a receiver would see.
        if rng.random() < 0.5:
            data = data.replace(b"\x07", b"\x00")
        accepted += len(decoder.feed(data))
        try:
            decode(data)
        except FrameError:
            pass
        else:
            accepted += 1
    assert accepted == 0
    counts = decoder.counts()
    assert counts.crc_errors + counts.malformed > 500


def _flip(wire: bytes, rng: np.random.Generator) -> bytes:
    data = bytearray(wire)
    kind = rng.integers(0, 3)
    if kind == 0:  # one bit
        bit = int(rng.integers(0, len(data) * 8))
        data[bit // 8] ^= 1 << (bit % 8)
    elif kind == 1:  # two bits anywhere
        for bit in rng.choice(len(data) * 8, size=2, replace=False):
            data[bit // 8] ^= 1 << (bit % 8)
    else:  # a burst of up to 16 bits
        length = int(rng.integers(2, 17))
        start = int(rng.integers(0, len(data) * 8 - length))
        for bit in range(start, start + length):
            if bit in (start, start + length - 1) or rng.random() < 0.5:
                data[bit // 8] ^= 1 << (bit % 8)
    return bytes(data)


def test_bit_flips_and_bursts_are_never_accepted() -> None:
    rng = np.random.default_rng(2)
    decoder = FrameDecoder()
    good = 0
    for i in range(2000):
        frame = _random_frame(rng, i)
        wire = encode(frame)
        corrupted = _flip(wire, rng)
        # The extra 0x00 ends the corrupted copy even when the flip hit its delimiter.
        for accepted in decoder.feed(corrupted + b"\x00" + encode(frame)):
            # Only the clean copy that follows may come out, exactly as sent.
            assert accepted == frame
            good += 1
    counts = decoder.counts()
    assert good == 2000
    assert counts.frames_ok == 2000
    assert counts.crc_errors + counts.malformed >= 2000


def test_truncated_frames_are_rejected_and_the_next_one_is_read() -> None:
    wire = (GOLDEN_DIR / "frame_v1_5v5.bin").read_bytes()
    decoder = FrameDecoder()
    for cut in range(1, len(wire) - 1):
        with pytest.raises(FrameError):
            decode(wire[:cut])
        # A frame cut short by a lost link, then the next full frame.
        assert decoder.feed(wire[:cut] + b"\x00" + wire) == [MATCH_5V5]
    assert decoder.counts().frames_ok == len(wire) - 2
    assert decoder.counts().malformed + decoder.counts().crc_errors == len(wire) - 2


def test_oversized_garbage_is_skipped_without_growing() -> None:
    rng = np.random.default_rng(3)
    decoder = FrameDecoder()
    garbage = rng.integers(1, 256, size=50_000, dtype=np.uint8).tobytes()
    frames = _feed_in_chunks(decoder, garbage + b"\x00" + encode(MATCH_5V5), rng)
    assert frames == [MATCH_5V5]
    assert decoder.counts().malformed == 1
    assert len(decoder._buffer) <= MAX_BODY_BYTES
    # An over-long frame that does end in 0x00 is refused by its length too.
    with pytest.raises(FrameError, match="too long"):
        decode(garbage[: MAX_BODY_BYTES + 1])


def test_garbage_then_delimiter_resynchronises() -> None:
    decoder = FrameDecoder()
    frames = decoder.feed(b"\x13\x37noise" + b"\x00" + encode(MATCH_5V5) + b"\x00\x00")
    assert frames == [MATCH_5V5]


def test_lossy_link_accepts_no_corrupt_frame_and_counts_gaps() -> None:
    rng = np.random.default_rng(4)
    sent = [_random_frame(rng, i) for i in range(20_000)]
    air = impair(b"".join(encode(f) for f in sent), rng, byte_drop_p=0.01, bit_error_p=1e-4)
    decoder = FrameDecoder()
    received = _feed_in_chunks(decoder, air, rng)
    counts = decoder.counts()
    corrupt = sum(frame != sent[frame.seq] for frame in received)
    assert corrupt == 0
    # Every frame between the first and the last one received is either received or missed.
    span = received[-1].seq - received[0].seq + 1
    assert counts.frames_missed == span - len(received)
    assert counts.seq_gaps > 1000
    assert 0.2 * len(sent) < len(received) < 0.8 * len(sent)
    print(
        f"lossy link: sent {len(sent)}, accepted {len(received)}, corrupt accepted {corrupt}, "
        f"seq gaps {counts.seq_gaps}, frames missed {counts.frames_missed}, "
        f"crc errors {counts.crc_errors}, malformed {counts.malformed}"
    )


def test_impair_is_deterministic_and_validated() -> None:
    data = bytes(range(256)) * 4
    a = impair(data, np.random.default_rng(5), byte_drop_p=0.1, bit_error_p=0.01)
    b = impair(data, np.random.default_rng(5), byte_drop_p=0.1, bit_error_p=0.01)
    assert a == b
    assert len(a) < len(data)
    assert impair(data, np.random.default_rng(5)) == data
    with pytest.raises(ValueError, match="byte_drop_p"):
        impair(data, np.random.default_rng(5), byte_drop_p=1.5)

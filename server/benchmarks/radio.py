"""Radio frame v1 codec speed: a five-a-side frame encoded and decoded, beside a bare copy.

The baselines are the floor for the same bytes in the same process: packing the 94-byte
payload with one struct call, and finding the delimiters of a received frame.
"""

from __future__ import annotations

import struct

from server.benchmarks.harness import Case, median_us
from server.radio.decoder import FrameDecoder
from server.radio.demo import demo_world_and_plan
from server.radio.frame import encode, frame_from_plan
from server.radio.link import wire_time_ns

_PAYLOAD_5V5 = struct.Struct("<BBHIhhB" + "BBhhhhh" * 5 + "B" + "hh" * 5)


def cases(quick: bool) -> list[Case]:
    min_time_s = 0.05 if quick else 0.3
    world, plan = demo_world_and_plan(1_000_000_000)
    frame = frame_from_plan(plan, world, seq=1, t_ms=1000)
    wire = encode(frame)
    values = [1] * len(_PAYLOAD_5V5.unpack(bytes(_PAYLOAD_5V5.size)))
    decoder = FrameDecoder()
    wire_us = {baud: wire_time_ns(len(wire), baud) / 1e3 for baud in (9600, 115200)}
    extra = {
        "frame_bytes": len(wire),
        "wire_time_us_9600": wire_us[9600],
        "wire_time_us_115200": wire_us[115200],
    }
    return [
        Case(
            "radio frame_from_plan+encode 5v5",
            median_us(
                lambda: encode(frame_from_plan(plan, world, seq=1, t_ms=1000)),
                min_time_s=min_time_s,
            ),
            "one struct.pack of the payload",
            median_us(lambda: _PAYLOAD_5V5.pack(*values), min_time_s=min_time_s),
            extra=extra,
        ),
        Case(
            "radio decode 5v5 (streaming decoder)",
            median_us(lambda: decoder.feed(wire), min_time_s=min_time_s),
            "bytes.split on the delimiter",
            median_us(lambda: wire.split(b"\x00"), min_time_s=min_time_s),
            extra=extra,
        ),
    ]

"""docs/radio.md shows the golden bytes exactly: firmware authors copy them into their tests."""

from __future__ import annotations

import re
from pathlib import Path

from server.radio.frame import crc16, encode_payload
from tests.radio.golden_frames import GOLDEN_DIR, HALT_UNSEEN, MATCH_5V5

DOC = Path(__file__).parents[2] / "docs" / "radio.md"
DUMP_LINE = re.compile(r"^[0-9a-f]{4}  ((?:[0-9a-f]{2} ?)+)$")


def _dumps(text: str) -> list[bytes]:
    """Every hex dump (offset-prefixed lines) in the document's code blocks."""
    dumps = []
    for block in re.findall(r"```\n(.*?)```", text, flags=re.DOTALL):
        lines = [DUMP_LINE.match(line) for line in block.strip().splitlines()]
        if lines and all(lines):
            dumps.append(bytes.fromhex("".join(m.group(1) for m in lines if m)))
    return dumps


def test_doc_hex_dumps_are_the_golden_bytes() -> None:
    text = DOC.read_text(encoding="utf-8")
    dumps = _dumps(text)
    assert dumps == [encode_payload(MATCH_5V5), (GOLDEN_DIR / "frame_v1_5v5.bin").read_bytes()]
    assert (GOLDEN_DIR / "frame_v1_halt_unseen.bin").read_bytes().hex(" ") in text
    for frame in (MATCH_5V5, HALT_UNSEEN):
        assert f"0x{crc16(encode_payload(frame)):04X}" in text

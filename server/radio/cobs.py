"""COBS byte stuffing (Cheshire & Baker, 1999): removes every 0x00 so 0x00 can end a frame.

The canonical form: a block of 254 non-zero bytes ends with code 0xFF and no implicit zero, and
no trailing 0x01 follows a final 0xFF block (as in the widely copied reference C encoder).
"""

from __future__ import annotations

_MAX_BLOCK = 254  # data bytes behind a code byte of 0xFF


class CobsError(ValueError):
    """The bytes are not a valid COBS encoding."""


def cobs_encode(data: bytes) -> bytes:
    """Stuff ``data``: the result holds no 0x00 and is at most ``len(data) // 254 + 1`` longer."""
    out = bytearray()
    chunks = data.split(b"\x00")
    last_index = len(chunks) - 1
    for index, whole in enumerate(chunks):
        chunk = whole
        emitted_full_block = False
        while len(chunk) >= _MAX_BLOCK:
            out.append(0xFF)
            out += chunk[:_MAX_BLOCK]
            chunk = chunk[_MAX_BLOCK:]
            emitted_full_block = True
        # A chunk followed by a real zero always needs its code byte (the code stands for the
        # zero); the final chunk needs one unless a full block already ended the data exactly.
        if chunk or index != last_index or not emitted_full_block:
            out.append(len(chunk) + 1)
            out += chunk
    return bytes(out)


def cobs_decode(encoded: bytes) -> bytes:
    """Unstuff one frame body (without its 0x00 delimiter); raises CobsError when invalid."""
    if not encoded:
        raise CobsError("empty COBS body")
    out = bytearray()
    index = 0
    length = len(encoded)
    while index < length:
        code = encoded[index]
        if code == 0:
            raise CobsError(f"0x00 inside a COBS body at offset {index}")
        end = index + code
        if end > length:
            raise CobsError(
                f"COBS block at offset {index} claims {code - 1} bytes but only "
                f"{length - index - 1} remain"
            )
        block = encoded[index + 1 : end]
        if 0 in block:
            raise CobsError(f"0x00 inside a COBS body near offset {index}")
        out += block
        index = end
        if code != 0xFF and index < length:
            out.append(0)
    return bytes(out)

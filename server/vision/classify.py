"""One-lookup colour classification of BGR pixels (paper section 2.2), as numba kernels.

``lut_class`` is the single per-pixel step every kernel shares: three shifts into one table
index, one load. ``classify_image`` gives the whole class image, for the dashboard's view and
for tests; the blob finder (server.vision.blobs) calls ``lut_class`` itself and never stores it.
"""

from __future__ import annotations

from typing import TypeAlias

import numba
import numpy as np
import numpy.typing as npt

from server.vision.profile import ColourProfile, Lut, build_lut

FrameBGR: TypeAlias = npt.NDArray[np.uint8]
"""A camera frame: uint8, shape (h, w, 3), BGR (OpenCV's own order), C-contiguous."""
ClassImage: TypeAlias = npt.NDArray[np.uint8]
"""Class ids per pixel: uint8, shape (h, w); 0 is unclassified."""


@numba.njit(cache=True, nogil=True, inline="always")
def lut_class(b, g, r, lut, shift, bits):  # type: ignore[no-untyped-def]
    """The class of one pixel (b, g, r as int32: uint8 shifts would wrap)."""
    return lut[((b >> shift) << (2 * bits)) | ((g >> shift) << bits) | (r >> shift)]


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _classify_kernel(frame: FrameBGR, lut: Lut, shift: int, bits: int, out: ClassImage) -> None:
    h, w = frame.shape[0], frame.shape[1]
    for y in range(h):
        for x in range(w):
            out[y, x] = lut_class(
                np.int32(frame[y, x, 0]),
                np.int32(frame[y, x, 1]),
                np.int32(frame[y, x, 2]),
                lut,
                shift,
                bits,
            )


def classify_image(frame: FrameBGR, profile: ColourProfile, lut: Lut | None = None) -> ClassImage:
    """The class id of every pixel of a BGR frame (every class, one pass)."""
    if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
        raise ValueError(f"expected a uint8 (h, w, 3) BGR frame, got {frame.dtype} {frame.shape}")
    table = build_lut(profile) if lut is None else lut
    out = np.empty(frame.shape[:2], dtype=np.uint8)
    _classify_kernel(np.ascontiguousarray(frame), table, profile.shift, profile.bits, out)
    return out

"""Blob finding: one run-length pass for all colour classes together, then run labelling.

After CMVision / ssl-vision: pixels are classified by one table lookup and encoded as runs of
equal class, runs that touch in adjacent rows are joined by union-find, and each blob's area,
moments and box are summed from its runs. To make the pass the fastest stage, a sparse scan
(every ``step``-th pixel of every ``step``-th row) first finds where any blob class is, and the
full-resolution pass then runs only in boxes around those places; ``step=1`` is the plain full
frame pass, kept as the reference the fast path is tested against.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from server.vision.classify import FrameBGR, lut_class
from server.vision.profile import ColourProfile, build_lut

# Columns of the blob statistics table.
S_CLASS, S_AREA, S_SX, S_SY, S_SXX, S_SYY, S_SXY, S_X0, S_X1, S_Y0, S_Y1 = range(11)
N_STATS = 11
# Entries of the info vector the kernel returns.
I_BLOBS, I_RUNS_OVERFLOW, I_BLOBS_OVERFLOW, I_BOXES, I_FINE_PX = range(5)


@numba.njit(cache=True, nogil=True)
def _find(parent: npt.NDArray[np.int32], i: int) -> int:
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _encode_box(frame, lut, shift, bits, y0, y1, x0, x1, step, runs, n):  # type: ignore[no-untyped-def]
    """Append the runs of blob classes in a box, sampling every ``step``-th pixel; run
    coordinates are in sample units. Returns the new run count (may exceed capacity)."""
    cap = runs.shape[0]
    for row, y in enumerate(range(y0, y1, step)):
        cur = 0
        start = 0
        col = 0
        for x in range(x0, x1, step):
            c = lut_class(
                np.int32(frame[y, x, 0]),
                np.int32(frame[y, x, 1]),
                np.int32(frame[y, x, 2]),
                lut,
                shift,
                bits,
            )
            if c != cur:
                if cur != 0:
                    if n < cap:
                        runs[n, 0] = row
                        runs[n, 1] = start
                        runs[n, 2] = col
                        runs[n, 3] = cur
                    n += 1
                cur = c
                start = col
            col += 1
        if cur != 0:
            if n < cap:
                runs[n, 0] = row
                runs[n, 1] = start
                runs[n, 2] = col
                runs[n, 3] = cur
            n += 1
    return n


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _label(runs, start, end, parent, same_class, touch):  # type: ignore[no-untyped-def]
    """Union-find over runs[start:end] (row-major): runs in adjacent rows that overlap
    (``touch``=1: or touch diagonally) join; roots are each component's first run."""
    for i in range(start, end):
        parent[i] = i
    prev_s = start
    prev_e = start
    i = start
    while i < end:
        y = runs[i, 0]
        cur_s = i
        while i < end and runs[i, 0] == y:
            i += 1
        if prev_e > prev_s and runs[prev_s, 0] == y - 1:
            j = prev_s
            for k in range(cur_s, i):
                b0 = runs[k, 1]
                b1 = runs[k, 2]
                while j < prev_e and runs[j, 2] + touch <= b0:
                    j += 1
                m = j
                while m < prev_e and runs[m, 1] < b1 + touch:
                    if not same_class or runs[m, 3] == runs[k, 3]:
                        ra = _find(parent, m)
                        rb = _find(parent, k)
                        if ra < rb:
                            parent[rb] = ra
                        elif rb < ra:
                            parent[ra] = rb
                    m += 1
        prev_s = cur_s
        prev_e = i


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _box_stats(runs, start, end, parent, label, y0, x0, stats, nb, min_area):  # type: ignore[no-untyped-def]
    """Sum each component's statistics (pixel coordinates) into stats[nb:], keep those of at
    least ``min_area`` pixels; returns the new blob count, or -1 when the table is full."""
    cap = stats.shape[0]
    first = nb
    for i in range(start, end):
        r = _find(parent, i)
        if r == i:
            if nb >= cap:
                return -1
            label[i] = nb
            stats[nb, S_CLASS] = runs[i, 3]
            for s in range(1, N_STATS):
                stats[nb, s] = 0.0
            stats[nb, S_X0] = 1e18
            stats[nb, S_Y0] = 1e18
            stats[nb, S_X1] = -1.0
            stats[nb, S_Y1] = -1.0
            nb += 1
        b = label[r]
        y = float(runs[i, 0] + y0)
        a = float(runs[i, 1] + x0)
        e = float(runs[i, 2] + x0 - 1)  # last pixel of the run
        n = e - a + 1.0
        sx = n * (a + e) * 0.5
        sxx = (e * (e + 1.0) * (2.0 * e + 1.0) - (a - 1.0) * a * (2.0 * a - 1.0)) / 6.0
        stats[b, S_AREA] += n
        stats[b, S_SX] += sx
        stats[b, S_SY] += n * y
        stats[b, S_SXX] += sxx
        stats[b, S_SYY] += n * y * y
        stats[b, S_SXY] += y * sx
        stats[b, S_X0] = min(stats[b, S_X0], a)
        stats[b, S_X1] = max(stats[b, S_X1], e)
        stats[b, S_Y0] = min(stats[b, S_Y0], y)
        stats[b, S_Y1] = max(stats[b, S_Y1], y)
    kept = first
    for b in range(first, nb):
        if stats[b, S_AREA] >= min_area:
            if kept != b:
                stats[kept, :] = stats[b, :]
            kept += 1
    return kept


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _merge_boxes(boxes, k):  # type: ignore[no-untyped-def]
    """Merge boxes (y0, y1, x0, x1; exclusive ends) that overlap or touch; returns the count."""
    changed = True
    while changed:
        changed = False
        i = 0
        while i < k:
            j = i + 1
            while j < k:
                if (
                    boxes[i, 0] <= boxes[j, 1]
                    and boxes[j, 0] <= boxes[i, 1]
                    and boxes[i, 2] <= boxes[j, 3]
                    and boxes[j, 2] <= boxes[i, 3]
                ):
                    boxes[i, 0] = min(boxes[i, 0], boxes[j, 0])
                    boxes[i, 1] = max(boxes[i, 1], boxes[j, 1])
                    boxes[i, 2] = min(boxes[i, 2], boxes[j, 2])
                    boxes[i, 3] = max(boxes[i, 3], boxes[j, 3])
                    k -= 1
                    boxes[j, :] = boxes[k, :]
                    changed = True
                else:
                    j += 1
            i += 1
    return k


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _find_blobs(frame, lut, shift, bits, step, min_area, runs, parent, label, boxes, stats, info):  # type: ignore[no-untyped-def]
    h, w = frame.shape[0], frame.shape[1]
    info[:] = 0
    k = 0
    if step > 1:
        n = _encode_box(frame, lut, shift, bits, 0, h, 0, w, step, runs, 0)
        if n > runs.shape[0]:
            k = -1  # a frame full of blob colour: the full pass is the honest answer
        else:
            _label(runs, 0, n, parent, False, 1)
            pad = 2 * step
            for i in range(n):
                r = _find(parent, i)
                if r == i:
                    if k >= boxes.shape[0]:
                        k = -1
                        break
                    label[i] = k
                    boxes[k, 0] = runs[i, 0]
                    boxes[k, 1] = runs[i, 0]
                    boxes[k, 2] = runs[i, 1]
                    boxes[k, 3] = runs[i, 2] - 1
                    k += 1
                else:
                    b = label[r]
                    boxes[b, 1] = max(boxes[b, 1], runs[i, 0])
                    boxes[b, 2] = min(boxes[b, 2], runs[i, 1])
                    boxes[b, 3] = max(boxes[b, 3], runs[i, 2] - 1)
            if k > 0:
                for b in range(k):  # sample units -> padded pixel box, exclusive ends
                    boxes[b, 0] = max(0, boxes[b, 0] * step - pad)
                    boxes[b, 1] = min(h, boxes[b, 1] * step + 1 + pad)
                    boxes[b, 2] = max(0, boxes[b, 2] * step - pad)
                    boxes[b, 3] = min(w, boxes[b, 3] * step + 1 + pad)
                k = _merge_boxes(boxes, k)
                area = 0
                for b in range(k):
                    area += (boxes[b, 1] - boxes[b, 0]) * (boxes[b, 3] - boxes[b, 2])
                if area * 2 > h * w:
                    k = -1
    if step <= 1 or k < 0:
        boxes[0, 0] = 0
        boxes[0, 1] = h
        boxes[0, 2] = 0
        boxes[0, 3] = w
        k = 1
    nb = 0
    for b in range(k):
        y0, y1, x0, x1 = boxes[b, 0], boxes[b, 1], boxes[b, 2], boxes[b, 3]
        info[I_FINE_PX] += (y1 - y0) * (x1 - x0)
        n = _encode_box(frame, lut, shift, bits, y0, y1, x0, x1, 1, runs, 0)
        if n > runs.shape[0]:
            info[I_RUNS_OVERFLOW] = 1
            n = runs.shape[0]
        _label(runs, 0, n, parent, True, 0)
        nb_new = _box_stats(runs, 0, n, parent, label, y0, x0, stats, nb, min_area)
        if nb_new < 0:
            info[I_BLOBS_OVERFLOW] = 1
            break
        nb = nb_new
    info[I_BLOBS] = nb
    info[I_BOXES] = k
    return nb


@dataclass(frozen=True, slots=True)
class Blobs:
    """Blobs of one frame, one entry per blob; pixel coordinates (pixel centres are integers)."""

    class_id: npt.NDArray[np.int64]
    area_px: npt.NDArray[np.float64]
    cx_px: npt.NDArray[np.float64]
    cy_px: npt.NDArray[np.float64]
    width_px: npt.NDArray[np.float64]
    height_px: npt.NDArray[np.float64]
    elongation: npt.NDArray[np.float64]
    """Ratio of the principal standard deviations (1 for a disc)."""
    runs_overflow: bool = False
    blobs_overflow: bool = False
    boxes: int = 0
    fine_px: int = 0
    """Pixels the full-resolution pass classified (the whole frame when step is 1)."""

    def __len__(self) -> int:
        return int(self.class_id.shape[0])


class BlobFinder:
    """Reusable buffers and tables for finding the blobs of frames from one camera."""

    def __init__(
        self,
        profile: ColourProfile,
        *,
        step: int = 1,
        min_area_px: int = 4,
        max_runs: int = 1 << 18,
        max_blobs: int = 4096,
        max_boxes: int = 1024,
    ) -> None:
        if step < 1:
            raise ValueError(f"step must be at least 1, got {step}")
        self.profile = profile
        self.step = step
        self.min_area_px = min_area_px
        self.lut = build_lut(profile, blobs_only=True)
        self._runs = np.zeros((max_runs, 4), dtype=np.int32)
        self._parent = np.zeros(max_runs, dtype=np.int32)
        self._label = np.zeros(max_runs, dtype=np.int32)
        self._boxes = np.zeros((max_boxes, 4), dtype=np.int64)
        self._stats = np.zeros((max_blobs, N_STATS), dtype=np.float64)
        self._info = np.zeros(5, dtype=np.int64)

    def raw(self, frame: FrameBGR) -> npt.NDArray[np.float64]:
        """The statistics table of the frame's blobs (a view into a reused buffer)."""
        nb = _find_blobs(
            frame,
            self.lut,
            self.profile.shift,
            self.profile.bits,
            self.step,
            self.min_area_px,
            self._runs,
            self._parent,
            self._label,
            self._boxes,
            self._stats,
            self._info,
        )
        return self._stats[:nb]

    def find(self, frame: FrameBGR) -> Blobs:
        s = self.raw(frame)
        area = s[:, S_AREA]
        cx = s[:, S_SX] / area
        cy = s[:, S_SY] / area
        # Central second moments, plus 1/12 for each pixel's own extent.
        vxx = s[:, S_SXX] / area - cx * cx + 1.0 / 12.0
        vyy = s[:, S_SYY] / area - cy * cy + 1.0 / 12.0
        vxy = s[:, S_SXY] / area - cx * cy
        half_trace = 0.5 * (vxx + vyy)
        root = np.sqrt(np.maximum(0.25 * (vxx - vyy) ** 2 + vxy * vxy, 0.0))
        major = half_trace + root
        minor = np.maximum(half_trace - root, 1e-12)
        info = self._info
        return Blobs(
            class_id=s[:, S_CLASS].astype(np.int64),
            area_px=area.copy(),
            cx_px=cx,
            cy_px=cy,
            width_px=s[:, S_X1] - s[:, S_X0] + 1.0,
            height_px=s[:, S_Y1] - s[:, S_Y0] + 1.0,
            elongation=np.sqrt(major / minor),
            runs_overflow=bool(info[I_RUNS_OVERFLOW]),
            blobs_overflow=bool(info[I_BLOBS_OVERFLOW]),
            boxes=int(info[I_BOXES]),
            fine_px=int(info[I_FINE_PX]),
        )

"""Numba kernels behind identification: blob filters, pixels to field, marker pairing.

They take the blob statistics table of server.vision.blobs directly, so a frame's few dozen
blobs cost microseconds rather than the tens of numpy calls the same steps would take.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from server.vision.blobs import (
    S_AREA,
    S_CLASS,
    S_SX,
    S_SXX,
    S_SXY,
    S_SY,
    S_SYY,
    S_X0,
    S_X1,
    S_Y0,
    S_Y1,
)

# Kinds of object a blob can be, the row of the candidate table's kind column.
BALL, HOME, HEADING, OPPONENT = 0, 1, 2, 3
# Columns of the candidate table.
C_KIND, C_U, C_V, C_RATIO, C_X, C_Y, C_THETA, C_KEEP = range(8)
N_COLS = 8


@numba.njit(cache=True, nogil=True)
def candidates(stats, kind_of_class, expected_px, mpp2, grid_px, limits, out):  # type: ignore[no-untyped-def]
    """Blobs of a searched kind that pass the size, fill and shape filters, into ``out``.

    ``limits`` = (min ratio, min ball ratio, max ratio, min fill, max elongation). The area
    ratio is the blob's area over the area its kind should cover at that place in the image.
    Returns (kept, rejected).
    """
    n = 0
    rejected = 0
    gh, gw = mpp2.shape[0], mpp2.shape[1]
    for b in range(stats.shape[0]):
        cls = int(stats[b, S_CLASS])
        kind = kind_of_class[cls] if cls < kind_of_class.shape[0] else -1
        if kind < 0:
            continue
        area = stats[b, S_AREA]
        cx = stats[b, S_SX] / area
        cy = stats[b, S_SY] / area
        vxx = stats[b, S_SXX] / area - cx * cx + 1.0 / 12.0
        vyy = stats[b, S_SYY] / area - cy * cy + 1.0 / 12.0
        vxy = stats[b, S_SXY] / area - cx * cy
        half = 0.5 * (vxx + vyy)
        root = math.sqrt(max(0.25 * (vxx - vyy) ** 2 + vxy * vxy, 0.0))
        elongation = math.sqrt((half + root) / max(half - root, 1e-12))
        box = (stats[b, S_X1] - stats[b, S_X0] + 1.0) * (stats[b, S_Y1] - stats[b, S_Y0] + 1.0)
        gi = min(max(int(cy / grid_px + 0.5), 0), gh - 1)
        gj = min(max(int(cx / grid_px + 0.5), 0), gw - 1)
        ratio = area * mpp2[gi, gj] / expected_px[kind]
        min_ratio = limits[1] if kind == BALL else limits[0]
        if (
            ratio < min_ratio
            or ratio > limits[2]
            or area / box < limits[3]
            or elongation > limits[4]
            or n >= out.shape[0]
        ):
            rejected += 1
            continue
        out[n, C_KIND] = kind
        out[n, C_U] = cx
        out[n, C_V] = cy
        out[n, C_RATIO] = ratio
        out[n, C_THETA] = np.nan
        out[n, C_KEEP] = 1.0
        n += 1
    return n, rejected


@numba.njit(cache=True, nogil=True)
def place(cand, upts, H, camera, heights, ball_diameter_m, offset_m, tolerance):  # type: ignore[no-untyped-def]
    """Field positions of the candidates (from undistorted pixels ``upts``), with the parallax
    correction when ``camera`` = (x, y, z) has z > 0; drops team markers on a ball's rim;
    pairs team markers with heading markers (best pairs first). Returns the rim rejections."""
    n = cand.shape[0]
    for i in range(n):
        u, v = upts[i, 0], upts[i, 1]
        w = H[2, 0] * u + H[2, 1] * v + H[2, 2]
        gx = (H[0, 0] * u + H[0, 1] * v + H[0, 2]) / w
        gy = (H[1, 0] * u + H[1, 1] * v + H[1, 2]) / w
        if camera[2] > 0:
            k = (camera[2] - heights[int(cand[i, C_KIND])]) / camera[2]
            gx = camera[0] + (gx - camera[0]) * k
            gy = camera[1] + (gy - camera[1]) * k
        cand[i, C_X] = gx
        cand[i, C_Y] = gy
    rim = 0
    for i in range(n):
        if cand[i, C_KIND] != HOME:
            continue
        for j in range(n):
            if (
                cand[j, C_KIND] == BALL
                and math.hypot(cand[i, C_X] - cand[j, C_X], cand[i, C_Y] - cand[j, C_Y])
                < ball_diameter_m
            ):
                # The robot's body keeps its marker farther than this from the ball's centre:
                # such a blob is the ball's blurred rim, not a robot.
                cand[i, C_KEEP] = 0.0
                rim += 1
                break
    m = 0
    errs = np.empty(n * n)
    pair_i = np.empty(n * n, dtype=np.int64)
    pair_j = np.empty(n * n, dtype=np.int64)
    for i in range(n):
        if cand[i, C_KIND] != HOME or cand[i, C_KEEP] == 0.0:
            continue
        for j in range(n):
            if cand[j, C_KIND] != HEADING:
                continue
            d = math.hypot(cand[j, C_X] - cand[i, C_X], cand[j, C_Y] - cand[i, C_Y])
            if abs(d - offset_m) <= tolerance * offset_m:
                errs[m] = abs(d - offset_m)
                pair_i[m] = i
                pair_j[m] = j
                m += 1
    used = np.zeros(n, dtype=np.bool_)
    for p in np.argsort(errs[:m]):
        i, j = pair_i[p], pair_j[p]
        if used[i] or used[j]:
            continue
        used[i] = True
        used[j] = True
        cand[i, C_THETA] = math.atan2(cand[j, C_Y] - cand[i, C_Y], cand[j, C_X] - cand[i, C_X])
    return rim

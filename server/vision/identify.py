"""Identification: blobs to the ball, home robots (position and heading) and opponents.

Paper section 2.3: "us" and "them" by the team colour at each robot's centre; a home robot's
heading from its team marker to its heading marker (DESIGN.md §6). Blobs are judged by their
size on the carpet (area through the calibration's local scale), fill and elongation, so the
same thresholds hold at any resolution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from server.vision.calibration import Calibration
from server.vision.measure import (
    BALL,
    C_KEEP,
    C_KIND,
    C_RATIO,
    C_THETA,
    C_U,
    C_V,
    C_X,
    C_Y,
    HEADING,
    HOME,
    N_COLS,
    OPPONENT,
    candidates,
    place,
)

_GRID_PX = 32
MIN_AREA_RATIO, MAX_AREA_RATIO = 0.3, 2.2
MIN_BALL_AREA_RATIO = 0.2  # a ball half hidden under a robot's edge is still the ball
MAX_ELONGATION = 2.2
MIN_FILL = 0.45
PAIR_TOLERANCE = 0.4  # heading marker within 40 % of its nominal offset


@dataclass(frozen=True, slots=True)
class Sighting:
    """One object seen in one frame, on the field (metres) and in the image (pixels)."""

    x_m: float
    y_m: float
    u_px: float
    v_px: float
    theta_rad: float = math.nan
    """Heading of a home robot; NaN when its heading marker was not found (or for others)."""
    area_ratio: float = 1.0
    """Blob area over the nominal marker (or ball) area: near 1 for a clear view."""
    robot_id: int = -1
    """The id the source read off the robot (a league vision packet's robot_id); -1 when, as
    with our own markers, identity is kept by tracking alone."""


@dataclass(frozen=True, slots=True)
class Detections:
    balls: tuple[Sighting, ...] = ()
    """Ball candidates, best first."""
    home: tuple[Sighting, ...] = ()
    opponents: tuple[Sighting, ...] = ()
    blobs: int = 0
    rejected: int = 0
    """Blobs of searched colours dropped by the size, fill or shape filters."""

    @property
    def seen(self) -> int:
        return min(len(self.balls), 1) + len(self.home) + len(self.opponents)


class Identifier:
    """Turns one frame's blob table into sightings, with tables precomputed for one camera."""

    def __init__(self, calibration: Calibration, *, max_candidates: int = 256) -> None:
        self.calibration = cal = calibration
        profile, markers = cal.profile, cal.markers
        self._kind_of_class = np.full(256, -1, dtype=np.int64)
        for kind, colour in (
            (BALL, markers.ball_colour),
            (HOME, markers.home_colour),
            (HEADING, markers.heading_colour),
            (OPPONENT, markers.opponent_colour),
        ):
            try:
                self._kind_of_class[profile.class_id(colour)] = kind
            except KeyError as error:
                raise ValueError(f"markers name a colour the profile lacks: {error}") from None
        w, h = cal.image_size
        gu = np.arange(0, w + _GRID_PX, _GRID_PX, dtype=np.float64)
        gv = np.arange(0, h + _GRID_PX, _GRID_PX, dtype=np.float64)
        uu, vv = np.meshgrid(gu, gv)
        # Carpet area per pixel over a coarse grid.
        self._mpp2 = (cal.metres_per_px(np.c_[uu.ravel(), vv.ravel()]) ** 2).reshape(uu.shape)
        cam = cal.camera_position_m
        self._camera = np.array(cam if cam is not None else (0.0, 0.0, 0.0), dtype=np.float64)
        self._heights = np.array(
            [
                markers.ball_radius_m,
                markers.robot_height_m,
                markers.robot_height_m,
                markers.robot_height_m,
            ]
        )
        # A surface at height h is nearer the lens, so its pixels cover less carpet, by the
        # square of (Cz - h) / Cz: the expected area in "carpet pixels" grows by the inverse.
        near = np.ones(4) if cam is None else ((cam[2] - self._heights) / cam[2]) ** 2
        areas = np.array([markers.ball_area_m2] + [markers.marker_area_m2] * 3)
        self._expected = areas / near
        self._limits = np.array(
            [MIN_AREA_RATIO, MIN_BALL_AREA_RATIO, MAX_AREA_RATIO, MIN_FILL, MAX_ELONGATION]
        )
        self._H = np.ascontiguousarray(cal.H_field_from_px)
        self._out = np.zeros((max_candidates, N_COLS), dtype=np.float64)
        min_mpp = float(np.sqrt(self._mpp2.min()))
        top = 1.0 if cam is None else (cam[2] - markers.robot_height_m) / cam[2]
        self.marker_diameter_px = markers.marker_diameter_m / (min_mpp * top)
        """About the smallest a marker appears anywhere in the image (sets the scan step)."""

    def scan_step(self) -> int:
        """The sparse scan's step: at least four samples across the smallest marker."""
        return max(1, int(self.marker_diameter_px // 4))

    def identify(self, stats: npt.NDArray[np.float64]) -> Detections:
        """Sightings from a blob statistics table (server.vision.blobs.BlobFinder.raw)."""
        n, rejected = candidates(
            stats,
            self._kind_of_class,
            self._expected,
            self._mpp2,
            float(_GRID_PX),
            self._limits,
            self._out,
        )
        cand = self._out[:n]
        upts = cand[:, C_U : C_V + 1]
        if self.calibration.camera_matrix is not None:
            upts = self.calibration.undistort_px(upts)
        markers = self.calibration.markers
        rejected += place(
            cand,
            np.ascontiguousarray(upts),
            self._H,
            self._camera,
            self._heights,
            markers.ball_diameter_m,
            markers.heading_offset_m,
            PAIR_TOLERANCE,
        )
        balls: list[Sighting] = []
        home: list[Sighting] = []
        opponents: list[Sighting] = []
        for row in cand.tolist():
            kind = row[C_KIND]
            if row[C_KEEP] == 0.0 or kind == HEADING:
                continue
            s = Sighting(row[C_X], row[C_Y], row[C_U], row[C_V], row[C_THETA], row[C_RATIO])
            (balls if kind == BALL else home if kind == HOME else opponents).append(s)
        balls.sort(key=lambda s: abs(math.log(s.area_ratio)))
        return Detections(tuple(balls), tuple(home), tuple(opponents), stats.shape[0], rejected)

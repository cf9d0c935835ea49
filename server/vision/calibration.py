"""Camera calibration: pixels to field metres, and the versioned JSON file (DESIGN.md §6).

The homography maps (undistorted) pixels to the carpet plane, fitted with cv2.findHomography
from four or more clicked field points. With the camera's position, a point seen on top of a
robot is corrected for parallax by similar triangles along the viewing ray; with intrinsics and
distortion, pixels are undistorted first (cv2.undistortPoints).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeAlias

import cv2
import numpy as np
import numpy.typing as npt

from server.errors import UserError
from server.textfile import parse_json, read_text_file
from server.vision.markers import MarkerSpec
from server.vision.profile import ColourProfile, default_profile

CALIBRATION_VERSION = 1
Points: TypeAlias = npt.NDArray[np.float64]
"""An (n, 2) array of points: pixels (u right, v down) or field metres (x, y)."""


class CalibrationError(UserError):
    """A calibration file or calibration input that cannot be used, and why."""


def _matrix(value: object, shape: tuple[int, ...], name: str) -> npt.NDArray[np.float64]:
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numbers in shape {list(shape)}") from None
    if array.shape != shape:
        raise ValueError(f"{name} must have shape {list(shape)}, got {list(array.shape)}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite")
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Calibration:
    """One camera's calibration: everything vision needs to turn its pixels into the field."""

    image_size: tuple[int, int]
    """(width, height) in pixels; frames of another size are rejected."""
    H_field_from_px: npt.NDArray[np.float64]
    camera_matrix: npt.NDArray[np.float64] | None = None
    dist_coeffs: npt.NDArray[np.float64] | None = None
    camera_position_m: tuple[float, float, float] | None = None
    """The lens centre in the field frame (z up); enables the parallax correction."""
    profile: ColourProfile = field(default_factory=default_profile)
    markers: MarkerSpec = field(default_factory=MarkerSpec)

    def __post_init__(self) -> None:
        w, h = self.image_size
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in (w, h)):
            raise ValueError(f"image_size must be two integers, got {list(self.image_size)}")
        if not (8 <= w <= 20000 and 8 <= h <= 20000):
            raise ValueError(f"image_size must be within [8, 20000] pixels, got {[w, h]}")
        H = _matrix(self.H_field_from_px, (3, 3), "homography")
        if abs(float(np.linalg.det(H))) < 1e-15 or np.linalg.cond(H) > 1e15:
            raise ValueError("homography is singular")
        corners = np.array([[0, 0, 1], [w - 1, 0, 1], [0, h - 1, 1], [w - 1, h - 1, 1]], float)
        scale = corners @ H.T
        if np.any(np.abs(scale[:, 2]) < 1e-12) or len(set(np.sign(scale[:, 2]))) != 1:
            raise ValueError("homography sends part of the image to infinity (horizon in view)")
        object.__setattr__(self, "H_field_from_px", H)
        object.__setattr__(self, "_H_px_from_field", np.linalg.inv(H))
        if (self.camera_matrix is None) != (self.dist_coeffs is None):
            raise ValueError("camera_matrix and dist_coeffs come together")
        if self.camera_matrix is not None and self.dist_coeffs is not None:
            K = _matrix(self.camera_matrix, (3, 3), "camera_matrix")
            if K[0, 0] <= 0 or K[1, 1] <= 0 or K[2, 2] != 1 or np.any(K[2, :2] != 0):
                raise ValueError("camera_matrix must be [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]")
            d = np.asarray(self.dist_coeffs, dtype=np.float64).reshape(-1)
            if d.shape[0] not in (4, 5, 8, 12, 14):
                raise ValueError("dist_coeffs must hold 4, 5, 8, 12 or 14 numbers")
            object.__setattr__(self, "camera_matrix", K)
            object.__setattr__(self, "dist_coeffs", _matrix(d, d.shape, "dist_coeffs"))
        if self.camera_position_m is not None:
            c = self.camera_position_m
            if len(c) != 3 or not all(isinstance(v, int | float) and math.isfinite(v) for v in c):
                raise ValueError("camera_position_m must be three finite numbers")
            if c[2] <= 0.3:
                raise ValueError(f"camera_position_m: height {c[2]} m must be above 0.3 m")

    # --- geometry ---------------------------------------------------------------------------

    def undistort_px(self, points_px: Points) -> Points:
        pts = np.asarray(points_px, dtype=np.float64).reshape(-1, 2)
        if self.camera_matrix is None or self.dist_coeffs is None or pts.shape[0] == 0:
            return pts
        out = cv2.undistortPoints(
            pts.reshape(-1, 1, 2), self.camera_matrix, self.dist_coeffs, P=self.camera_matrix
        )
        return np.asarray(out, dtype=np.float64).reshape(-1, 2)

    def px_to_field(self, points_px: Points, height_m: float | npt.ArrayLike = 0.0) -> Points:
        """Field (x, y) of points seen at pixels, on surfaces ``height_m`` above the carpet."""
        pts = self.undistort_px(points_px)
        g = np.c_[pts, np.ones(pts.shape[0])] @ self.H_field_from_px.T
        ground = g[:, :2] / g[:, 2:3]
        return self._lift(ground, height_m, toward_camera=True)

    def field_to_px(self, points_m: Points, height_m: float | npt.ArrayLike = 0.0) -> Points:
        """Pixels where field points at ``height_m`` above the carpet appear (with distortion)."""
        pts = np.asarray(points_m, dtype=np.float64).reshape(-1, 2)
        ground = self._lift(pts, height_m, toward_camera=False)
        H_inv: npt.NDArray[np.float64] = object.__getattribute__(self, "_H_px_from_field")
        p = np.c_[ground, np.ones(ground.shape[0])] @ H_inv.T
        px: Points = p[:, :2] / p[:, 2:3]
        if self.camera_matrix is None or self.dist_coeffs is None or px.shape[0] == 0:
            return px
        K = self.camera_matrix
        normal = np.c_[(px[:, 0] - K[0, 2]) / K[0, 0], (px[:, 1] - K[1, 2]) / K[1, 1]]
        obj = np.c_[normal, np.ones(normal.shape[0])].reshape(-1, 1, 3)
        zero = np.zeros(3)
        out, _ = cv2.projectPoints(obj, zero, zero, K, self.dist_coeffs)
        return np.asarray(out, dtype=np.float64).reshape(-1, 2)

    def _lift(self, points: Points, height_m: float | npt.ArrayLike, toward_camera: bool) -> Points:
        # A point at height h on the ray from the lens C to ground point g sits at
        # C + (g - C) * (Cz - h) / Cz; the inverse scales by Cz / (Cz - h).
        if self.camera_position_m is None:
            return points
        cx, cy, cz = self.camera_position_m
        h = np.broadcast_to(np.asarray(height_m, dtype=np.float64), points.shape[:1])
        k = (cz - h) / cz if toward_camera else cz / (cz - h)
        c = np.array([cx, cy])
        lifted: Points = c + (points - c) * k[:, None]
        return lifted

    def metres_per_px(self, points_px: Points, height_m: float = 0.0) -> npt.NDArray[np.float64]:
        """The local scale (square root of the area one pixel covers) at each pixel."""
        pts = np.asarray(points_px, dtype=np.float64).reshape(-1, 2)
        o = self.px_to_field(pts, height_m)
        dx = self.px_to_field(pts + np.array([1.0, 0.0]), height_m) - o
        dy = self.px_to_field(pts + np.array([0.0, 1.0]), height_m) - o
        return np.sqrt(np.abs(dx[:, 0] * dy[:, 1] - dx[:, 1] * dy[:, 0]))

    def with_profile(self, profile: ColourProfile) -> Calibration:
        return Calibration(
            self.image_size,
            self.H_field_from_px,
            self.camera_matrix,
            self.dist_coeffs,
            self.camera_position_m,
            profile,
            self.markers,
        )

    # --- file form --------------------------------------------------------------------------

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {
            "version": CALIBRATION_VERSION,
            "image_size": list(self.image_size),
            "homography": self.H_field_from_px.tolist(),
        }
        if self.camera_matrix is not None and self.dist_coeffs is not None:
            data["camera_matrix"] = self.camera_matrix.tolist()
            data["dist_coeffs"] = self.dist_coeffs.tolist()
        if self.camera_position_m is not None:
            data["camera_position_m"] = list(self.camera_position_m)
        data["colour_profile"] = self.profile.to_json()
        data["markers"] = self.markers.to_json()
        return data

    @staticmethod
    def from_json(data: object) -> Calibration:
        """Parse the file form; raises ValueError naming the bad field."""
        if not isinstance(data, Mapping):
            raise ValueError("a calibration must be a JSON object")
        version = data.get("version", CALIBRATION_VERSION)
        if version != CALIBRATION_VERSION:
            raise ValueError(f"version {version!r} is not supported (this console reads 1)")
        for key in ("image_size", "homography"):
            if key not in data:
                raise ValueError(f"missing {key!r}")
        size = data["image_size"]
        if not isinstance(size, list) or len(size) != 2:
            raise ValueError("image_size must be [width, height]")
        position = data.get("camera_position_m")
        if position is not None and not (isinstance(position, list) and len(position) == 3):
            raise ValueError("camera_position_m must be [x, y, z]")
        return Calibration(
            image_size=(size[0], size[1]),
            H_field_from_px=_matrix(data["homography"], (3, 3), "homography"),
            camera_matrix=data.get("camera_matrix"),
            dist_coeffs=data.get("dist_coeffs"),
            camera_position_m=None if position is None else tuple(position),
            profile=(
                ColourProfile.from_json(data["colour_profile"])
                if "colour_profile" in data
                else default_profile()
            ),
            markers=MarkerSpec.from_json(data["markers"]) if "markers" in data else MarkerSpec(),
        )


def load_calibration(path: str | Path) -> Calibration:
    """Read a calibration file; any problem is one CalibrationError naming the file."""
    try:
        text = read_text_file(path, "calibration")
    except UserError as error:
        raise CalibrationError(str(error)) from None
    try:
        data = parse_json(text)
    except ValueError as error:  # malformed, or nested deeper than Python's recursion limit
        raise CalibrationError(f"calibration {path}: {error}") from None
    try:
        return Calibration.from_json(data)
    except (ValueError, TypeError) as error:
        raise CalibrationError(f"calibration {path}: {error}") from None


def save_calibration(calibration: Calibration, path: str | Path) -> None:
    Path(path).write_text(json.dumps(calibration.to_json(), indent=2) + "\n", encoding="utf-8")


def homography_from_points(
    points_px: npt.ArrayLike,
    points_m: npt.ArrayLike,
    *,
    camera_matrix: npt.ArrayLike | None = None,
    dist_coeffs: npt.ArrayLike | None = None,
) -> tuple[npt.NDArray[np.float64], float]:
    """The pixel-to-field homography from four or more clicked carpet points, and its RMS
    residual in metres. Pixels are undistorted first when intrinsics are given."""
    px = np.asarray(points_px, dtype=np.float64).reshape(-1, 2)
    fm = np.asarray(points_m, dtype=np.float64).reshape(-1, 2)
    if px.shape != fm.shape:
        raise ValueError(f"{px.shape[0]} pixel points but {fm.shape[0]} field points")
    if px.shape[0] < 4:
        raise ValueError(f"a homography needs at least 4 points, got {px.shape[0]}")
    if not (np.all(np.isfinite(px)) and np.all(np.isfinite(fm))):
        raise ValueError("points must be finite numbers")
    for pts, name in ((px, "pixel"), (fm, "field")):
        centred = pts - pts.mean(axis=0)
        spread = np.linalg.svd(centred, compute_uv=False)
        if spread[1] <= 1e-6 * max(spread[0], 1e-12):
            raise ValueError(f"the {name} points are (nearly) on one line")
    if camera_matrix is not None and dist_coeffs is not None:
        K = np.asarray(camera_matrix, dtype=np.float64)
        d = np.asarray(dist_coeffs, dtype=np.float64)
        px = np.asarray(cv2.undistortPoints(px.reshape(-1, 1, 2), K, d, P=K), np.float64)
        px = px.reshape(-1, 2)
    H, _ = cv2.findHomography(px, fm, 0)
    if H is None:
        raise ValueError("no homography fits these points (three or more collinear?)")
    g = np.c_[px, np.ones(px.shape[0])] @ H.T
    residual = g[:, :2] / g[:, 2:3] - fm
    return np.asarray(H, dtype=np.float64), float(np.sqrt(np.mean(np.sum(residual**2, axis=1))))

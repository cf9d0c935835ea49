"""The simulator's overhead camera: BGR frames of a WorldState, drawn to the marker spec.

A pinhole camera looks straight down on the field (DESIGN.md §6 markers, nominal colours); the
image is lit unevenly (gradient and vignette), slightly blurred, optionally lens-distorted and
given sensor noise, so vision is tested on frames like a real camera's. ``calibration()`` gives
the matching calibration, as a person would measure it for a real camera.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from server.field import DEFAULT_FIELD, FieldSpec
from server.vision.calibration import Calibration
from server.vision.markers import DEFAULT_MARKERS, MarkerSpec
from server.vision.profile import default_profile
from server.world import WorldState

_SHIFT = 4  # sub-pixel bits for cv2 drawing: centres and radii to 1/16 pixel
_BODY_BGR = (32, 32, 32)
_FLOOR_BGR = (70, 70, 70)
_LINE_WIDTH_M = 0.01
_WALL_M = 0.02
_BANK_SLACK = 1 << 20  # noise bank: a frame's worth plus this many offsets


@dataclass(frozen=True, slots=True)
class Lighting:
    """Light falling on the field: ``level`` overall, a linear ``gradient`` (relative change
    from one image edge to the other, along u and v) and a ``vignette`` (relative loss at the
    image corners)."""

    level: float = 1.0
    gradient: tuple[float, float] = (0.25, 0.10)
    vignette: float = 0.30

    def __post_init__(self) -> None:
        values = (self.level, *self.gradient, self.vignette)
        if not all(math.isfinite(v) for v in values):
            raise ValueError("lighting values must be finite")
        if not 0.1 <= self.level <= 1.9 or not 0 <= self.vignette < 0.9:
            raise ValueError("lighting: level must be in [0.1, 1.9] and vignette in [0, 0.9)")
        if any(abs(g) >= 1.0 for g in self.gradient):
            raise ValueError("lighting: each gradient must be within (-1, 1)")

    def gain(self, width_px: int, height_px: int) -> npt.NDArray[np.float32]:
        u = np.linspace(-0.5, 0.5, width_px, dtype=np.float32)[None, :]
        v = np.linspace(-0.5, 0.5, height_px, dtype=np.float32)[:, None]
        ramp = 1.0 + self.gradient[0] * u + self.gradient[1] * v
        r2 = (u * u + v * v) / 0.5
        return np.clip(self.level * ramp * (1.0 - self.vignette * r2), 0.0, 1.99)


EVEN_LIGHT = Lighting(level=1.0, gradient=(0.0, 0.0), vignette=0.05)
UNEVEN_LIGHT = Lighting()
DIM_CORNER_LIGHT = Lighting(level=0.85, gradient=(0.45, -0.3), vignette=0.4)


@dataclass(frozen=True, slots=True)
class CameraSpec:
    width_px: int = 780
    height_px: int = 580
    lens_height_m: float = 3.0
    view_m: float = 3.2
    """Width of carpet seen across the image (sets the focal length)."""
    lens_xy_m: tuple[float, float] = (0.0, 0.0)
    yaw_rad: float = 0.0
    """Turn of the image about the optical axis (0: image right is field +x)."""
    lighting: Lighting = UNEVEN_LIGHT
    noise_sigma: float = 2.5
    noise_bank: bool = True
    """Take each frame's noise from a bank at random offsets (see SimCamera._noise)."""
    blur_sigma_px: float = 0.7
    distortion: tuple[float, ...] | None = None
    """OpenCV distortion coefficients (k1, k2, p1, p2[, k3]), or None for an ideal lens."""
    field_spec: FieldSpec = DEFAULT_FIELD
    markers: MarkerSpec = DEFAULT_MARKERS

    def __post_init__(self) -> None:
        if not (16 <= self.width_px <= 8192 and 16 <= self.height_px <= 8192):
            raise ValueError(f"camera size {self.width_px}x{self.height_px} is out of range")
        if not self.lens_height_m > self.markers.robot_height_m + 0.3:
            raise ValueError("the lens must be well above the robots")
        if self.view_m <= 0 or self.noise_sigma < 0 or self.blur_sigma_px < 0:
            raise ValueError("view_m must be positive, noise and blur non-negative")
        if self.distortion is not None and len(self.distortion) not in (4, 5):
            raise ValueError("distortion must be 4 or 5 OpenCV coefficients")


class SimCamera:
    """Renders frames of a world; reuses its background, light and noise tables between frames."""

    def __init__(
        self, spec: CameraSpec | None = None, *, bank_rng: np.random.Generator | None = None
    ) -> None:
        """``bank_rng`` draws the noise bank (default: a generator seeded 0), so a frame
        depends only on the world and the generator given to ``render``."""
        self.spec = spec = CameraSpec() if spec is None else spec
        w, h = spec.width_px, spec.height_px
        f = w * spec.lens_height_m / spec.view_m
        self.K = np.array([[f, 0.0, (w - 1) / 2.0], [0.0, f, (h - 1) / 2.0], [0.0, 0.0, 1.0]])
        c, s = math.cos(spec.yaw_rad), math.sin(spec.yaw_rad)
        self.R = np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])  # field -> camera
        self.C = np.array([spec.lens_xy_m[0], spec.lens_xy_m[1], spec.lens_height_m])
        t = -self.R @ self.C
        H_px_from_field = self.K @ np.c_[self.R[:, 0], self.R[:, 1], t]
        H = np.linalg.inv(H_px_from_field)
        self._ideal = Calibration((w, h), H / H[2, 2], camera_position_m=(*self.C.tolist(),))
        profile = default_profile()
        self._bgr = {c.name: c.bgr for c in profile.classes}
        self._background = self._draw_background()
        gain = spec.lighting.gain(w, h)
        self._gain = cv2.merge([np.round(gain * 128).astype(np.uint8)] * 3)
        self._maps = self._distortion_maps() if spec.distortion is not None else None
        # Noise by table: a uniform byte picks a quantile of N(0, sigma), split into the
        # positive and negative parts that saturating adds and subtracts apply.
        q = [
            statistics.NormalDist(0.0, max(spec.noise_sigma, 1e-9)).inv_cdf((i + 0.5) / 256)
            for i in range(256)
        ]
        levels = np.clip(np.round(q), -255, 255)
        self._noise_pos = np.maximum(levels, 0).astype(np.uint8)
        self._noise_neg = np.maximum(-levels, 0).astype(np.uint8)
        self._bank: tuple[npt.NDArray[np.uint8], npt.NDArray[np.uint8]] | None = None
        if spec.noise_bank and spec.noise_sigma > 0:
            bank_rng = np.random.default_rng(0) if bank_rng is None else bank_rng
            self._bank = self._split(bank_rng, w * h * 3 + _BANK_SLACK)

    def calibration(self) -> Calibration:
        """The calibration of this camera (the homography of the undistorted image)."""
        d = self.spec.distortion
        return Calibration(
            self._ideal.image_size,
            self._ideal.H_field_from_px,
            camera_matrix=None if d is None else self.K,
            dist_coeffs=None if d is None else np.array(d, dtype=np.float64),
            camera_position_m=self._ideal.camera_position_m,
            markers=self.spec.markers,
        )

    # --- drawing ----------------------------------------------------------------------------

    def _px(self, points_m: npt.ArrayLike, height_m: float = 0.0) -> npt.NDArray[np.int32]:
        px = self._ideal.field_to_px(np.asarray(points_m, dtype=np.float64), height_m)
        return np.round(px * (1 << _SHIFT)).astype(np.int32)

    def _radius(self, radius_m: float, height_m: float) -> int:
        r_px = self.K[0, 0] * radius_m / (self.C[2] - height_m)
        return round(float(r_px) * (1 << _SHIFT))

    def _draw_background(self) -> npt.NDArray[np.uint8]:
        spec = self.spec
        fs = spec.field_spec
        img = np.empty((spec.height_px, spec.width_px, 3), dtype=np.uint8)
        img[:] = _FLOOR_BGR
        hl, hw, gw, gd = fs.half_length_m, fs.half_width_m, fs.goal_width_m / 2, fs.goal_depth_m
        wall = _WALL_M
        white = self._bgr["white"]
        outer = [
            [-hl - wall, -hw - wall],
            [hl + wall, -hw - wall],
            [hl + wall, hw + wall],
            [-hl - wall, hw + wall],
        ]
        cv2.fillPoly(img, [self._px(outer)], white, cv2.LINE_AA, _SHIFT)
        for sign in (-1.0, 1.0):  # goal boxes with their walls, behind each goal line
            back = sign * (hl + gd)
            box = [
                [sign * hl, -gw - wall],
                [back + sign * wall, -gw - wall],
                [back + sign * wall, gw + wall],
                [sign * hl, gw + wall],
            ]
            cv2.fillPoly(img, [self._px(box)], white, cv2.LINE_AA, _SHIFT)
            inner = [[sign * (hl - wall), -gw], [back, -gw], [back, gw], [sign * (hl - wall), gw]]
            cv2.fillPoly(img, [self._px(inner)], self._bgr["field"], cv2.LINE_AA, _SHIFT)
        carpet = [[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]]
        cv2.fillPoly(img, [self._px(carpet)], self._bgr["field"], cv2.LINE_AA, _SHIFT)
        thick = max(1, round(_LINE_WIDTH_M * self.K[0, 0] / self.C[2]))
        line = [[0.0, -hw], [0.0, hw]]
        cv2.polylines(img, [self._px(line)], False, white, thick, cv2.LINE_AA, _SHIFT)
        angles = np.linspace(0, 2 * math.pi, 73)
        circle = np.c_[0.25 * np.cos(angles), 0.25 * np.sin(angles)]
        cv2.polylines(img, [self._px(circle)], True, white, thick, cv2.LINE_AA, _SHIFT)
        for sign in (-1.0, 1.0):  # defence areas
            area = [
                [sign * hl, -0.4],
                [sign * (hl - 0.22), -0.4],
                [sign * (hl - 0.22), 0.4],
                [sign * hl, 0.4],
            ]
            cv2.polylines(img, [self._px(area)], False, white, thick, cv2.LINE_AA, _SHIFT)
        return img

    def _distortion_maps(self) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        # For each pixel of the distorted frame, where it comes from in the ideal image.
        w, h = self.spec.width_px, self.spec.height_px
        u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        pts = np.stack([u.ravel(), v.ravel()], axis=1).reshape(-1, 1, 2)
        dist = np.array(self.spec.distortion, dtype=np.float64)
        ideal = cv2.undistortPoints(pts, self.K, dist, P=self.K).reshape(h, w, 2)
        return ideal[..., 0].astype(np.float32), ideal[..., 1].astype(np.float32)

    def render_clean(self, world: WorldState) -> npt.NDArray[np.uint8]:
        """The scene's own colours (no light, optics or noise): what the markers are."""
        img = self._background.copy()
        m = self.spec.markers
        top, half = m.robot_height_m, m.marker_diameter_m / 2.0
        # (x, y, radius, colour) per disc, in drawing order: the ball lies below the robots.
        discs: list[tuple[float, float, float, tuple[int, int, int]]] = []
        for robot in world.home:
            hx = robot.x_m + m.heading_offset_m * math.cos(robot.theta_rad)
            hy = robot.y_m + m.heading_offset_m * math.sin(robot.theta_rad)
            discs.append((robot.x_m, robot.y_m, m.robot_radius_m, _BODY_BGR))
            discs.append((robot.x_m, robot.y_m, half, self._bgr[m.home_colour]))
            discs.append((hx, hy, half, self._bgr[m.heading_colour]))
        for opp in world.opponents:
            discs.append((opp.x_m, opp.y_m, m.robot_radius_m, _BODY_BGR))
            discs.append((opp.x_m, opp.y_m, half, self._bgr[m.opponent_colour]))
        if world.ball is not None:
            r = m.ball_radius_m
            ((u, v),) = self._px([[world.ball.x_m, world.ball.y_m]], r)
            cv2.circle(
                img,
                (int(u), int(v)),
                self._radius(r, r),
                self._bgr[m.ball_colour],
                -1,
                cv2.LINE_AA,
                _SHIFT,
            )
        if discs:
            centres = self._px([(d[0], d[1]) for d in discs], top).tolist()  # one projection
            for (u, v), (_, _, r, bgr) in zip(centres, discs, strict=True):
                cv2.circle(img, (u, v), self._radius(r, top), bgr, -1, cv2.LINE_AA, _SHIFT)
        return img

    def render(self, world: WorldState, rng: np.random.Generator) -> npt.NDArray[np.uint8]:
        """One camera frame of the world: uint8 BGR, shape (height, width, 3)."""
        img = cv2.multiply(self.render_clean(world), self._gain, scale=1.0 / 128.0)
        if self.spec.blur_sigma_px > 0:
            img = cv2.GaussianBlur(img, (3, 3), self.spec.blur_sigma_px)
        if self._maps is not None:
            img = cv2.remap(
                img, self._maps[0], self._maps[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE
            )
        if self.spec.noise_sigma > 0:
            pos, neg = self._noise(rng, img.shape)
            img = cv2.subtract(cv2.add(img, pos), neg)
        return np.asarray(img, dtype=np.uint8)

    def _noise(
        self, rng: np.random.Generator, shape: tuple[int, ...]
    ) -> tuple[npt.NDArray[np.uint8], npt.NDArray[np.uint8]]:
        """This frame's noise, as the parts saturating add and subtract apply.

        Drawing fresh noise costs more than the rest of the frame, so with ``noise_bank`` each
        frame takes a window at a random offset into a bank drawn once (from ``bank_rng``):
        every pixel still gets independent N(0, sigma) noise within a frame.
        """
        n = int(np.prod(shape))
        if self._bank is None:
            pos, neg = self._split(rng, n)
            return pos.reshape(shape), neg.reshape(shape)
        pos, neg = self._bank
        i = int(rng.integers(0, pos.shape[0] - n + 1))  # one offset for both: one draw
        return pos[i : i + n].reshape(shape), neg[i : i + n].reshape(shape)

    def _split(
        self, rng: np.random.Generator, n: int
    ) -> tuple[npt.NDArray[np.uint8], npt.NDArray[np.uint8]]:
        u = np.asarray(rng.integers(0, 256, size=n, dtype=np.uint8))
        pos = np.asarray(cv2.LUT(u, self._noise_pos), dtype=np.uint8).ravel()
        neg = np.asarray(cv2.LUT(u, self._noise_neg), dtype=np.uint8).ravel()
        return pos, neg

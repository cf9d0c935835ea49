"""Colour profiles and the lookup table built from them (paper section 2.2, colour segmentation).

A class is a nominal colour with an angle threshold around its direction in BGR space and a
brightness range: uneven light scales a surface's BGR vector, so its direction holds while its
length changes. The table is built once over the camera's own BGR format, quantised to ``bits``
per channel; the hot path then classifies a pixel with one lookup (server.vision.blobs).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, TypeAlias

import numpy as np
import numpy.typing as npt

Lut: TypeAlias = npt.NDArray[np.uint8]
"""A class lookup table: uint8, length 2**(3*bits), indexed (b << 2*bits) | (g << bits) | r."""

UNCLASSIFIED = 0
MIN_BITS, MAX_BITS = 4, 7


@dataclass(frozen=True, slots=True)
class ColourClass:
    """One colour class: pixels within ``max_angle_deg`` of ``bgr``'s direction, at a
    brightness between ``min_gain`` and ``max_gain`` times the nominal colour's."""

    name: str
    bgr: tuple[int, int, int]
    max_angle_deg: float
    min_gain: float = 0.35
    max_gain: float = 1.6
    blob: bool = True
    """Whether blobs of this class are searched for (markers, ball); the field and lines are not."""

    def __post_init__(self) -> None:
        if not self.name or not isinstance(self.name, str):
            raise ValueError(f"colour class name must be a non-empty string, got {self.name!r}")
        where = f"colour {self.name!r}"
        if len(self.bgr) != 3 or not all(
            isinstance(v, int) and not isinstance(v, bool) and 0 <= v <= 255 for v in self.bgr
        ):
            raise ValueError(f"{where}: bgr must be three integers in [0, 255], got {self.bgr!r}")
        if max(self.bgr) < 16:
            raise ValueError(f"{where}: bgr {self.bgr} is too dark to define a colour direction")
        for name in ("max_angle_deg", "min_gain", "max_gain"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"{where}: {name} must be a number, got {value!r}")
            if not math.isfinite(value) or value <= 0:
                raise ValueError(f"{where}: {name} must be positive and finite, got {value!r}")
        if self.max_angle_deg > 45:
            raise ValueError(f"{where}: max_angle_deg must be at most 45, got {self.max_angle_deg}")
        if self.min_gain >= self.max_gain:
            raise ValueError(f"{where}: min_gain must be less than max_gain")


@dataclass(frozen=True, slots=True)
class ColourProfile:
    """The colour classes of one camera; class ids are 1 + the index in ``classes``."""

    classes: tuple[ColourClass, ...]
    bits: int = 6
    min_value: int = 32
    """Pixels whose brightest channel is below this stay unclassified (shadows, robot bodies)."""

    def __post_init__(self) -> None:
        if not self.classes:
            raise ValueError("a colour profile needs at least one class")
        if len(self.classes) > 254:
            raise ValueError("a colour profile holds at most 254 classes")
        names = [c.name for c in self.classes]
        if len(set(names)) != len(names):
            raise ValueError(f"colour class names must be unique, got {names}")
        if isinstance(self.bits, bool) or not isinstance(self.bits, int):
            raise ValueError(f"profile bits must be an integer, got {self.bits!r}")
        if not MIN_BITS <= self.bits <= MAX_BITS:
            raise ValueError(f"profile bits must be in [{MIN_BITS}, {MAX_BITS}], got {self.bits}")
        if isinstance(self.min_value, bool) or not isinstance(self.min_value, int):
            raise ValueError(f"profile min_value must be an integer, got {self.min_value!r}")
        if not 0 <= self.min_value <= 255:
            raise ValueError(f"profile min_value must be in [0, 255], got {self.min_value}")

    def class_id(self, name: str) -> int:
        for index, colour in enumerate(self.classes):
            if colour.name == name:
                return index + 1
        raise KeyError(f"no colour class named {name!r} (have {[c.name for c in self.classes]})")

    @property
    def shift(self) -> int:
        return 8 - self.bits

    def to_json(self) -> dict[str, Any]:
        return {
            "bits": self.bits,
            "min_value": self.min_value,
            "classes": [
                {
                    "name": c.name,
                    "bgr": list(c.bgr),
                    "max_angle_deg": c.max_angle_deg,
                    "min_gain": c.min_gain,
                    "max_gain": c.max_gain,
                    "blob": c.blob,
                }
                for c in self.classes
            ],
        }

    @staticmethod
    def from_json(data: object) -> ColourProfile:
        """Parse ``to_json``'s form; raises ValueError naming the bad field."""
        if not isinstance(data, Mapping):
            raise ValueError("colour_profile must be an object")
        raw_classes = data.get("classes")
        if not isinstance(raw_classes, list):
            raise ValueError("colour_profile.classes must be a list")
        classes = []
        for i, raw in enumerate(raw_classes):
            if not isinstance(raw, Mapping):
                raise ValueError(f"colour_profile.classes[{i}] must be an object")
            try:
                bgr = raw["bgr"]
                if not isinstance(bgr, list):
                    raise ValueError(f"colour_profile.classes[{i}].bgr must be a list")
                classes.append(
                    ColourClass(
                        name=raw["name"],
                        bgr=tuple(bgr),
                        max_angle_deg=raw["max_angle_deg"],
                        min_gain=raw.get("min_gain", 0.35),
                        max_gain=raw.get("max_gain", 1.6),
                        blob=bool(raw.get("blob", True)),
                    )
                )
            except KeyError as missing:
                raise ValueError(f"colour_profile.classes[{i}] lacks {missing}") from None
        return ColourProfile(
            classes=tuple(classes),
            bits=data.get("bits", 6),
            min_value=data.get("min_value", 32),
        )


def default_profile() -> ColourProfile:
    """DESIGN.md §6's nominal colours. Yellow's cone is narrow because a blurred orange-on-green
    edge mixes to a colour only about 6 degrees from yellow; the field's is wide on purpose."""
    return ColourProfile(
        classes=(
            ColourClass("orange", (0, 120, 255), max_angle_deg=7.0),
            ColourClass("yellow", (0, 220, 230), max_angle_deg=4.0),
            ColourClass("blue", (220, 90, 20), max_angle_deg=9.0),
            ColourClass("pink", (180, 80, 250), max_angle_deg=8.0),
            ColourClass("white", (240, 240, 240), max_angle_deg=6.0, min_gain=0.45, blob=False),
            ColourClass("field", (40, 140, 40), max_angle_deg=20.0, min_gain=0.3, blob=False),
        )
    )


def _angles_and_gains(
    bgr: npt.NDArray[np.float64], nominal: tuple[int, int, int]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Angle (degrees) of each colour to the nominal direction, and its projected brightness
    relative to the nominal colour."""
    n = np.asarray(nominal, dtype=np.float64)
    n_len = float(np.linalg.norm(n))
    unit = n / n_len
    along = bgr @ unit
    length = np.maximum(np.linalg.norm(bgr, axis=-1), 1e-9)
    angle_deg = np.degrees(np.arccos(np.clip(along / length, -1.0, 1.0)))
    return angle_deg, along / n_len


def classify_colours(profile: ColourProfile, bgr: npt.ArrayLike) -> npt.NDArray[np.uint8]:
    """The class id of each colour (shape (..., 3), any numeric type), by the profile's rule.

    A colour belongs to the class whose cone it sits deepest in (smallest angle relative to the
    class's own threshold); colours in no cone, or too dark, are unclassified (0).
    """
    colours = np.asarray(bgr, dtype=np.float64)
    flat = colours.reshape(-1, 3)
    best = np.full(flat.shape[0], np.inf)
    out = np.zeros(flat.shape[0], dtype=np.uint8)
    for index, colour in enumerate(profile.classes):
        angle, gain = _angles_and_gains(flat, colour.bgr)
        score = angle / colour.max_angle_deg
        ok = (score <= 1.0) & (gain >= colour.min_gain) & (gain <= colour.max_gain) & (score < best)
        best[ok] = score[ok]
        out[ok] = index + 1
    out[flat.max(axis=1) < profile.min_value] = UNCLASSIFIED
    return out.reshape(colours.shape[:-1])


def build_lut(profile: ColourProfile, *, blobs_only: bool = False) -> Lut:
    """The lookup table over every quantised BGR cell, judged at the cell's centre colour.

    With ``blobs_only`` the classes that are not blob classes map to 0, so the blob finder's
    runs see only markers and the ball.
    """
    levels = 1 << profile.bits
    step = 256 / levels
    centres = (np.arange(levels, dtype=np.float64) + 0.5) * step
    b, g, r = np.meshgrid(centres, centres, centres, indexing="ij")
    lut = classify_colours(profile, np.stack([b, g, r], axis=-1)).reshape(-1)
    if blobs_only:
        keep = np.array([False] + [c.blob for c in profile.classes])
        lut = np.where(keep[lut], lut, 0).astype(np.uint8)
    return np.ascontiguousarray(lut, dtype=np.uint8)


def profile_from_samples(
    samples: Mapping[str, npt.ArrayLike],
    *,
    base: ColourProfile | None = None,
    margin: float = 1.5,
) -> ColourProfile:
    """A profile from clicked pixel samples: name -> (n, 3) BGR values (at least 5 each).

    Each sampled class gets the samples' median colour as nominal, an angle threshold of
    ``margin`` times the samples' 99th-percentile angle (at least 2 degrees) and a brightness
    range widened by ``margin``. Classes of ``base`` (default: the default profile) that were
    not sampled are kept; new names are added as blob classes.
    """
    base = default_profile() if base is None else base
    classes = {c.name: c for c in base.classes}
    for name, raw in samples.items():
        pixels = np.asarray(raw, dtype=np.float64).reshape(-1, 3)
        if pixels.shape[0] < 5:
            raise ValueError(f"colour {name!r}: need at least 5 samples, got {pixels.shape[0]}")
        if not np.all(np.isfinite(pixels)) or pixels.min() < 0 or pixels.max() > 255:
            raise ValueError(f"colour {name!r}: samples must be BGR values in [0, 255]")
        nominal_f = np.median(pixels, axis=0)
        if nominal_f.max() < 16:
            raise ValueError(f"colour {name!r}: samples are too dark to define a colour")
        b, g, r = (round(float(v)) for v in nominal_f)
        nominal = (b, g, r)
        angle, gain = _angles_and_gains(pixels, nominal)
        old = classes.get(name)
        classes[name] = ColourClass(
            name=name,
            bgr=nominal,
            max_angle_deg=float(min(45.0, max(2.0, margin * np.percentile(angle, 99)))),
            min_gain=float(max(0.05, np.percentile(gain, 1) / margin)),
            max_gain=float(np.percentile(gain, 99) * margin),
            blob=True if old is None else old.blob,
        )
    return ColourProfile(tuple(classes.values()), bits=base.bits, min_value=base.min_value)

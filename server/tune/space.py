"""The search space: which planner parameters a tune varies, and over which bounds.

Read from the one parameter schema (server/maps/params.py) each time, so parameters that other
modules add to it are tunable with no change here. A range is the schema's, or a narrower one
given as ``name=lo:hi``; values move on the schema's step grid from ``lo``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from decimal import Decimal

from server.maps.params import PARAM_SPECS, ParamSpec

# The default search: one or two weights from each of MAPS' working fields.
DEFAULT_PARAMS = (
    "kick_opponent_height",
    "attack_robot_radius_m",
    "clear_path_height",
    "defend_opponent_height",
    "control_gain_margin_m",
)


class SpaceError(ValueError):
    """A search space that cannot be built; the message names the parameter."""


@dataclass(frozen=True, slots=True)
class Dimension:
    name: str
    low: float
    high: float
    step: float
    default: float

    def as_dict(self) -> dict[str, float | str]:
        return {"name": self.name, "low": self.low, "high": self.high, "step": self.step}


def _on_grid_high(low: float, high: float, step: float) -> float:
    """The largest value of the step grid from ``low`` that is <= ``high`` (decimal arithmetic,
    as Optuna checks it, so a range such as 0.05..1.5 by 0.01 is exact)."""
    d_low, d_step = Decimal(str(low)), Decimal(str(step))
    n = (Decimal(str(high)) - d_low) // d_step
    return float(d_low + n * d_step)


def _number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise SpaceError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise SpaceError(f"{what}: {text!r} is not finite")
    return value


def _dimension(item: str, specs: dict[str, ParamSpec]) -> Dimension:
    name, _, bounds = item.partition("=")
    name = name.strip()
    spec = specs.get(name)
    if spec is None:
        raise SpaceError(f"unknown parameter {name!r} (see GET /api/params for the names)")
    low, high = spec.min, spec.max
    if bounds:
        lo_text, sep, hi_text = bounds.partition(":")
        if not sep:
            raise SpaceError(f"{name}: bounds must be lo:hi, got {bounds!r}")
        low = _number(lo_text, f"{name} lower bound")
        high = _number(hi_text, f"{name} upper bound")
        if low < spec.min or high > spec.max:
            raise SpaceError(
                f"{name}: bounds {low:g}:{high:g} are outside the schema's "
                f"[{spec.min:g}, {spec.max:g}]"
            )
        if low >= high:
            raise SpaceError(f"{name}: lower bound {low:g} must be below upper bound {high:g}")
    high = _on_grid_high(low, high, spec.step)
    if high <= low:
        raise SpaceError(
            f"{name}: range {low:g}:{high:g} is narrower than one step ({spec.step:g})"
        )
    return Dimension(name, low, high, spec.step, spec.default)


def parse_space(text: str | None) -> tuple[Dimension, ...]:
    """Dimensions from ``a,b=lo:hi,...`` (None or empty: the default search)."""
    specs = {spec.name: spec for spec in PARAM_SPECS}
    items = [item.strip() for item in (text or ",".join(DEFAULT_PARAMS)).split(",")]
    items = [item for item in items if item]
    if not items:
        raise SpaceError("--params names no parameter")
    dims = tuple(_dimension(item, specs) for item in items)
    names = [dim.name for dim in dims]
    for name in names:
        if names.count(name) > 1:
            raise SpaceError(f"parameter {name!r} is named twice")
    return dims

"""The planner's one parameter set: every weight, height, radius and threshold of MAPS.

Each parameter is declared once, here, with its group, default, bounds, step, unit and help; the
API, the dashboard sliders, the viser GUI and validation all read this schema. Field heights are
in potential units ("u"): low values attract, high values repel (paper §3.4). The paper published
no values; docs/planner.md says why each default is what it is.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True, slots=True)
class ParamSpec:
    name: str
    group: str
    default: float
    min: float
    max: float
    step: float
    unit: str
    help: str

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


class ParamError(ValueError):
    """A rejected parameter value; ``name`` is the parameter it concerns."""

    def __init__(self, name: str, message: str) -> None:
        super().__init__(f"{name}: {message}")
        self.name = name


def _p(
    default: float, group: str, lo: float, hi: float, step: float, unit: str, help_text: str
) -> Any:
    return dataclasses.field(
        default=default,
        metadata={
            "group": group,
            "min": lo,
            "max": hi,
            "step": step,
            "unit": unit,
            "help": help_text,
        },
    )


@dataclass(frozen=True, slots=True)
class Params:
    """The tunable planner parameters. Construct with keywords; validated on construction."""

    # Base field (Figure 2): a ramp down to the opponent goal with raised goal-line corners.
    base_ramp_height: float = _p(
        40.0, "base", 0, 200, 1, "u", "base field height at the home goal line; 0 at the opponent's"
    )
    base_corner_height: float = _p(
        25.0, "base", 0, 200, 1, "u", "extra height at the opponent goal-line corners"
    )
    base_corner_radius_m: float = _p(
        0.45, "base", 0.05, 1.5, 0.01, "m", "reach of the raised goal-line corners"
    )
    # Robots' personal regions in the kick-to field (Algorithm 2).
    kick_opponent_height: float = _p(
        60.0, "kick_to", 0, 300, 1, "u", "peak of an opponent's region in the kick-to field"
    )
    kick_opponent_radius_m: float = _p(
        0.18, "kick_to", 0.05, 1.0, 0.01, "m", "radius of an opponent's region in the kick-to field"
    )
    kick_continuation_gain: float = _p(
        1.0, "kick_to", 0, 3, 0.05, "", "weight of high value continuation from the ball"
    )
    kick_dish_per_m2: float = _p(
        0.0,
        "kick_to",
        0,
        100,
        0.5,
        "u/m^2",
        "distance-from-ball dish (per m squared), kick-to field",
    )
    kick_dish_slope_per_m: float = _p(
        8.0, "kick_to", 0, 100, 0.5, "u/m", "distance-from-ball cone (per m), kick-to field"
    )
    kick_behind_gain: float = _p(
        1.0,
        "kick_to",
        0,
        3,
        0.05,
        "",
        "weight of the base field's rise on the line back from the ball (behind the ball)",
    )
    kick_back_height: float = _p(
        0.0,
        "kick_to",
        0,
        300,
        1,
        "u",
        "penalty on a kick straight back towards our goal line (scaled by how backwards)",
    )
    kick_short_height: float = _p(
        0.0, "kick_to", 0, 300, 1, "u", "peak, at the ball, of the penalty on too short a kick"
    )
    kick_short_radius_m: float = _p(
        0.25, "kick_to", 0.05, 1.5, 0.01, "m", "the shortest useful kick (the short cone's reach)"
    )
    # Attack go-to field (Algorithm 3).
    attack_robot_height: float = _p(
        35.0, "attack", 0, 300, 1, "u", "peak of every other robot's region in the attack field"
    )
    attack_robot_radius_m: float = _p(
        0.40, "attack", 0.05, 1.5, 0.01, "m", "radius of every other robot's region (keeps apart)"
    )
    position_mask_height: float = _p(
        40.0, "attack", 0, 300, 1, "u", "height of the field-position mask outside a role's zone"
    )
    position_mask_falloff_m: float = _p(
        0.30, "attack", 0.01, 1.5, 0.01, "m", "distance outside the zone at which the mask is full"
    )
    clear_path_height: float = _p(
        50.0, "attack", 0, 300, 1, "u", "plateau on cells occluded from the ball by another robot"
    )
    clear_path_radius_m: float = _p(
        0.09, "attack", 0.01, 0.5, 0.005, "m", "radius within which a robot blocks the line to ball"
    )
    attack_dish_per_m2: float = _p(
        20.0, "attack", 0, 100, 0.5, "u/m^2", "distance-from-robot dish (per m squared), attack"
    )
    # Defend go-to field (Algorithm 4); searched for its highest value.
    defend_opponent_height: float = _p(
        50.0, "defend", 0, 300, 1, "u", "peak of an opponent's (attractive) region in defence"
    )
    defend_opponent_radius_m: float = _p(
        0.35, "defend", 0.05, 1.5, 0.01, "m", "radius of an opponent's region in defence"
    )
    defend_home_height: float = _p(
        90.0, "defend", 0, 300, 1, "u", "depth of each other home robot's large negative region"
    )
    defend_home_radius_m: float = _p(
        0.35, "defend", 0.05, 1.5, 0.01, "m", "radius of each other home robot's negative region"
    )
    defend_dish_per_m2: float = _p(
        12.0, "defend", 0, 100, 0.5, "u/m^2", "negative distance-from-robot dish (per m squared)"
    )
    mark_distance_m: float = _p(
        0.22, "defend", 0.05, 1.0, 0.01, "m", "how far in front of the marked point, towards goal"
    )
    # Ball control (Algorithm 1's "are we in control of the ball"), with hysteresis.
    control_gain_margin_m: float = _p(
        0.03, "control", 0, 0.5, 0.01, "m", "we take control when this much nearer than them"
    )
    control_lose_margin_m: float = _p(
        0.08, "control", 0, 0.5, 0.01, "m", "we lose control when this much farther than them"
    )
    kicker_hysteresis_m: float = _p(
        0.05, "control", 0, 0.5, 0.01, "m", "a new kicker must be this much nearer the ball"
    )
    # The team: targets handed out in turn keep apart.
    target_spacing_m: float = _p(
        0.15, "team", 0, 0.5, 0.01, "m", "no two targets nearer than this (a robot's width)"
    )
    # Health and reallocation (docs/planner.md, "Health and reallocation").
    reallocation: float = _p(
        1.0,
        "team",
        0,
        1,
        1,
        "",
        "1: failed robots leave the fields and roles are reassigned; 0: off",
    )
    role_hysteresis_m: float = _p(
        0.5, "team", 0, 3, 0.05, "m", "a robot keeps its role unless a swap saves this much"
    )
    kicker_penalty_m: float = _p(
        1.0, "team", 0, 5, 0.05, "m", "added to a suspect, locked or ineffective robot's kick claim"
    )
    # The goalie's own behaviour (excluded from MAPS).
    goalie_depth_m: float = _p(
        0.08, "goalie", 0.0, 0.4, 0.01, "m", "how far in front of its goal line the goalie stands"
    )
    goal_area_depth_m: float = _p(
        0.25, "goalie", 0.05, 0.6, 0.01, "m", "depth of the goal area where the goalie clears"
    )
    goal_area_half_width_m: float = _p(
        0.40, "goalie", 0.1, 0.76, 0.01, "m", "half width of the goal area where the goalie clears"
    )

    def __post_init__(self) -> None:
        for spec in PARAM_SPECS:
            value = getattr(self, spec.name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ParamError(spec.name, f"must be a number, got {value!r}")
            if not math.isfinite(value):
                raise ParamError(spec.name, f"must be finite, got {value!r}")
            if not spec.min <= value <= spec.max:
                raise ParamError(spec.name, f"{value} is outside [{spec.min}, {spec.max}]")
            if isinstance(value, int):
                object.__setattr__(self, spec.name, float(value))

    def updated(self, changes: Mapping[str, object]) -> Params:
        """A new parameter set with ``changes`` applied, all or nothing.

        Raises ParamError naming the first offending parameter; ``self`` is never changed.
        """
        for name in changes:
            if name not in PARAM_NAMES:
                raise ParamError(name, "unknown parameter")
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]

    def as_dict(self) -> dict[str, float]:
        return {spec.name: float(getattr(self, spec.name)) for spec in PARAM_SPECS}

    def changed(self) -> dict[str, float]:
        """The parameters that differ from their defaults."""
        return {
            spec.name: float(getattr(self, spec.name))
            for spec in PARAM_SPECS
            if getattr(self, spec.name) != spec.default
        }


def _specs() -> tuple[ParamSpec, ...]:
    specs = []
    for fld in dataclasses.fields(Params):
        meta = fld.metadata
        specs.append(
            ParamSpec(
                name=fld.name,
                group=meta["group"],
                default=float(fld.default),  # type: ignore[arg-type]
                min=float(meta["min"]),
                max=float(meta["max"]),
                step=float(meta["step"]),
                unit=str(meta["unit"]),
                help=str(meta["help"]),
            )
        )
    return tuple(specs)


PARAM_SPECS: tuple[ParamSpec, ...] = _specs()
PARAM_NAMES: frozenset[str] = frozenset(spec.name for spec in PARAM_SPECS)
PARAM_GROUPS: tuple[str, ...] = tuple(dict.fromkeys(spec.group for spec in PARAM_SPECS))
DEFAULT_PARAMS = Params()


def params_schema(current: Params = DEFAULT_PARAMS) -> list[dict[str, Any]]:
    """Every parameter's spec with its current value, in declaration (group) order."""
    return [{**spec.as_dict(), "value": float(getattr(current, spec.name))} for spec in PARAM_SPECS]

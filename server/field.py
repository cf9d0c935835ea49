"""The field spec: the RoboCup'98 small-size field in metres and the planner grid over it.

This module is the only place where metres meet grid cells (docs/conventions.md). Cells are
indexed ``[iy, ix]``; cell ``(0, 0)`` is the corner at the home goal line (x = -length/2) on the
right-hand touch line (y = -width/2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TypeAlias

import numpy as np
import numpy.typing as npt

FloatGrid: TypeAlias = npt.NDArray[np.float32]
"""A working field or element as shown: float32, shape (ny, nx), indexed [iy, ix]."""
Grid64: TypeAlias = npt.NDArray[np.float64]
"""A field while it is being built: float64, shape (ny, nx), indexed [iy, ix]."""
BoolGrid: TypeAlias = npt.NDArray[np.bool_]

MAX_CELLS_PER_AXIS = 1000
MAX_FIELD_M = 20.0
"""No dimension of a field is longer (RoboCup's largest small-size field is 12 m); radio frames
carry positions in millimetres as 16-bit integers, so anything past 32.7 m from the centre
could not be sent anyway."""


@dataclass(frozen=True, slots=True)
class FieldSpec:
    """The playing field (metres) and the planner grid laid over it."""

    length_m: float = 2.74
    width_m: float = 1.525
    goal_width_m: float = 0.50
    goal_depth_m: float = 0.18
    nx: int = 30
    ny: int = 16

    def __post_init__(self) -> None:
        for name in ("length_m", "width_m", "goal_width_m", "goal_depth_m"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"field.{name} must be a number, got {value!r}")
            if not math.isfinite(value) or value <= 0:
                raise ValueError(f"field.{name} must be a positive finite number, got {value!r}")
            if value > MAX_FIELD_M:
                raise ValueError(f"field.{name} must be at most {MAX_FIELD_M:g} m, got {value!r}")
        if self.goal_width_m >= self.width_m:
            raise ValueError(
                f"field.goal_width_m ({self.goal_width_m}) must be less than width_m "
                f"({self.width_m})"
            )
        for name in ("nx", "ny"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int):
                raise ValueError(f"field.{name} must be an integer, got {value!r}")
            if not 2 <= value <= MAX_CELLS_PER_AXIS:
                raise ValueError(f"field.{name} must be in [2, {MAX_CELLS_PER_AXIS}], got {value}")

    @property
    def half_length_m(self) -> float:
        return self.length_m / 2.0

    @property
    def half_width_m(self) -> float:
        return self.width_m / 2.0

    @property
    def cell_w_m(self) -> float:
        """Cell size along x (metres)."""
        return self.length_m / self.nx

    @property
    def cell_h_m(self) -> float:
        """Cell size along y (metres)."""
        return self.width_m / self.ny

    @property
    def shape(self) -> tuple[int, int]:
        """Grid shape, (ny, nx)."""
        return (self.ny, self.nx)

    @property
    def opponent_goal_m(self) -> tuple[float, float]:
        """Centre of the opponent goal mouth (on the goal line at +x)."""
        return (self.half_length_m, 0.0)

    @property
    def home_goal_m(self) -> tuple[float, float]:
        """Centre of the home goal mouth (on the goal line at -x)."""
        return (-self.half_length_m, 0.0)

    def inside_walls(self, x_m: float, y_m: float, margin_m: float = 0.0) -> bool:
        """Whether a point lies within the walls (not counting the goals), shrunk by margin."""
        return (
            abs(x_m) <= self.half_length_m - margin_m and abs(y_m) <= self.half_width_m - margin_m
        )

    def inside_goal(self, x_m: float, y_m: float) -> bool:
        """Whether a point lies inside either goal box (behind a goal line, within the mouth)."""
        return (
            self.half_length_m < abs(x_m) <= self.half_length_m + self.goal_depth_m
            and abs(y_m) <= self.goal_width_m / 2.0
        )

    # --- metres <-> cells -------------------------------------------------------------------

    def cell_of(self, x_m: float, y_m: float) -> tuple[int, int]:
        """The cell (iy, ix) holding a point; points outside the grid clamp to the edge cell."""
        ix = math.floor((x_m + self.half_length_m) / self.cell_w_m)
        iy = math.floor((y_m + self.half_width_m) / self.cell_h_m)
        return (min(max(iy, 0), self.ny - 1), min(max(ix, 0), self.nx - 1))

    def centre_of(self, iy: int, ix: int) -> tuple[float, float]:
        """The centre (x_m, y_m) of cell (iy, ix)."""
        if not (0 <= iy < self.ny and 0 <= ix < self.nx):
            raise IndexError(f"cell ({iy}, {ix}) is outside the {self.ny}x{self.nx} grid")
        return (
            -self.half_length_m + (ix + 0.5) * self.cell_w_m,
            -self.half_width_m + (iy + 0.5) * self.cell_h_m,
        )

    def cell_centres(self) -> tuple[Grid64, Grid64]:
        """x_m and y_m of every cell centre, each shape (ny, nx). Read-only, cached."""
        return _cell_centres(self.length_m, self.width_m, self.nx, self.ny)


@lru_cache(maxsize=32)
def _cell_centres(length_m: float, width_m: float, nx: int, ny: int) -> tuple[Grid64, Grid64]:
    xs = -length_m / 2.0 + (np.arange(nx, dtype=np.float64) + 0.5) * (length_m / nx)
    ys = -width_m / 2.0 + (np.arange(ny, dtype=np.float64) + 0.5) * (width_m / ny)
    x_grid, y_grid = np.meshgrid(xs, ys)
    x_grid.setflags(write=False)
    y_grid.setflags(write=False)
    return x_grid, y_grid


DEFAULT_FIELD = FieldSpec()

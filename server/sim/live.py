"""The live simulator for ``serve``: a match stepped against a clock, with the operator's hooks.

Step, pause, speed, reset, teleport the ball or a robot, and inject a robot failure (the robot
stops obeying and stands still, as the dead robot of the '98 final did, paper §4.1). With
``external_radio=True`` the console's loop plans and sends radio bytes itself through
``radio_write``; otherwise the built-in planner plans.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from server.maps.control_arm import control_arm_plan
from server.sim.engine import Match, MatchConfig
from server.world import Plan, WorldState

MAX_SPEED = 50.0
MAX_CATCH_UP_S = 0.25
"""At most this much simulated time per call, so a stalled caller cannot make us spiral."""


class Simulator:
    """A match advanced by ``advance(wall_dt_s)``, at ``speed`` times real time, unless paused."""

    def __init__(
        self,
        config: MatchConfig | None = None,
        *,
        plan: Callable[[WorldState], Plan] | None = control_arm_plan,
        external_radio: bool = False,
        seed: int = 0,
        on_restart: Callable[[], None] | None = None,
    ) -> None:
        self._config = MatchConfig() if config is None else config
        self._plan = None if external_radio else plan
        self._on_restart = on_restart
        self.paused = False
        self._speed = 1.0
        self._debt_s = 0.0
        self.match = self._new_match(seed)

    def _new_match(self, seed: int) -> Match:
        match = Match(self._config, self._plan, np.random.default_rng(seed))
        match.on_restart = self._on_restart
        return match

    # --- time --------------------------------------------------------------------------------

    @property
    def speed(self) -> float:
        return self._speed

    @speed.setter
    def speed(self, value: float) -> None:
        if not (isinstance(value, int | float) and math.isfinite(value) and 0 < value <= MAX_SPEED):
            raise ValueError(f"speed must be in (0, {MAX_SPEED}], got {value!r}")
        self._speed = float(value)

    def pause(self) -> None:
        self.paused = True

    def resume(self) -> None:
        self.paused = False

    def step(self, n: int = 1) -> None:
        """Exactly ``n`` physics steps, paused or not (single-stepping for the operator)."""
        for _ in range(n):
            self.match.step()

    def advance(self, wall_dt_s: float) -> int:
        """Catch up with ``wall_dt_s`` of real time at the current speed; returns steps taken."""
        if self.paused or not math.isfinite(wall_dt_s) or wall_dt_s <= 0:
            return 0
        dt_s = self._config.physics.dt_s
        self._debt_s = min(self._debt_s + wall_dt_s * self._speed, MAX_CATCH_UP_S * self._speed)
        steps = int(self._debt_s / dt_s)
        self._debt_s -= steps * dt_s
        self.step(steps)
        return steps

    def reset(self, seed: int = 0) -> None:
        """A fresh match from kick-off (the same seed gives the same match)."""
        self.match = self._new_match(seed)
        self._debt_s = 0.0

    # --- the operator's hands ----------------------------------------------------------------

    def teleport_ball(self, x_m: float, y_m: float) -> None:
        self._check_point(x_m, y_m)
        self.match.physics.teleport_ball(x_m, y_m)
        self.match.referee.restarted()

    def teleport_robot(self, robot_id: int, x_m: float, y_m: float, theta_rad: float = 0.0) -> None:
        self._check_robot(robot_id)
        self._check_point(x_m, y_m)
        if not math.isfinite(theta_rad):
            raise ValueError(f"theta must be finite, got {theta_rad}")
        self.match.physics.teleport_home(robot_id, x_m, y_m, theta_rad)
        self.match.metrics.teleported()

    def inject_failure(self, robot_id: int) -> None:
        """Robot ``robot_id`` stops obeying: it ignores every frame and its wheels stop."""
        self._check_robot(robot_id)
        self.match.failed.add(robot_id)

    def repair(self, robot_id: int) -> None:
        self._check_robot(robot_id)
        self.match.failed.discard(robot_id)

    # --- what the console reads and writes ---------------------------------------------------

    def truth(self) -> WorldState:
        """The true world (the dashboard's ground-truth overlay)."""
        return self.match.truth()

    def radio_write(self, data: bytes) -> None:
        """Radio frame v1 bytes from the console to the robots (the simulated radio link)."""
        self.match.receive_bytes(data)

    def _check_robot(self, robot_id: int) -> None:
        if not 0 <= robot_id < len(self.match.firmware):
            raise ValueError(f"no robot {robot_id}; ids are 0..{len(self.match.firmware) - 1}")

    def _check_point(self, x_m: float, y_m: float) -> None:
        fld = self.match.field
        if not (math.isfinite(x_m) and math.isfinite(y_m) and fld.inside_walls(x_m, y_m)):
            raise ValueError(f"({x_m}, {y_m}) is not inside the field")

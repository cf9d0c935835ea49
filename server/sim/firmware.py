"""The robots' on-board software (paper §2.5): interpret radio frame v1 commands and drive.

Halt stops smoothly; goto navigates around robots, walls and the home goal area; kick gets
behind the ball on the line to the target and drives through it (paper §3.3). Between frames the
robot dead-reckons from its own wheel commands; with no valid frame for 300 ms it halts.
"""

from __future__ import annotations

import functools
import math
from collections import deque
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from server.field import DEFAULT_FIELD, FieldSpec
from server.radio.frame import RadioFrame
from server.sim.dig import DigConfig, StillBall, against_wall, along_wall
from server.sim.navigation import approach_direction, choose_heading
from server.world import Command

_NO_OBSTACLES = np.zeros((0, 3), dtype=np.float64)


def wrap_angle(angle_rad: float) -> float:
    """An angle wrapped to [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True, slots=True)
class FirmwareConfig:
    field: FieldSpec = DEFAULT_FIELD
    watchdog_ns: int = 300_000_000
    max_speed_mps: float = 1.0
    charge_speed_mps: float = 0.7
    max_accel_mps2: float = 1.5
    max_turn_rate_rad_s: float = 9.0
    max_turn_accel_rad_s2: float = 60.0
    heading_gain_per_s: float = 7.0
    wheel_track_m: float = 0.12
    robot_front_m: float = 0.075
    """Centre to front face (the kicker)."""
    avoid_radius_m: float = 0.08
    """The circle each robot counts as for avoidance (its own, and others' unless set below)."""
    teammate_radius_m: float | None = None
    """The circle each team-mate counts as (None: ``avoid_radius_m``); the gap the navigation
    keeps between faces is this plus ``avoid_radius_m`` less a robot's width."""
    opponent_radius_m: float | None = None
    """The same for opponents and blocks."""
    kicker: bool = True
    pose_delay_ns: int = 0
    """How old the firmware takes a frame's vision pose to be (0: current). Above 0 it applies
    the pose as a correction of its dead-reckoned pose of that age and keeps the wheel motion
    since, the way encoder odometry bridges vision and radio latency."""
    """False: no kicker (RoboRoos '98); the charge through the ball is the kick."""
    clearance_m: float = 0.04
    lookahead_m: float = 0.35
    arrive_tolerance_m: float = 0.025
    ball_radius_m: float = 0.02135
    kick_reach_m: float = 0.03
    kick_to_distance: bool = False
    """Scale kick power so the ball rolls to the target (False: always full power)."""
    ball_rolling_decel_mps2: float = 0.4
    may_enter_goal_area: bool = False
    """The goalie's firmware may enter its own goal area; everyone else's keeps out."""
    goal_area_depth_m: float = 0.25
    goal_area_half_width_m: float = 0.40
    home_goal_sign: float = -1.0
    """-1 when the robot's own goal is at -x (home team); +1 for the opposition's firmware."""
    stall_ns: int = 2_500_000_000
    backoff_ns: int = 400_000_000
    stall_move_m: float = 0.02
    stall_turn_rad: float = 0.25
    """Progress for stall detection: moved or turned this much since the reference pose. Well
    above vision's noise, or noise alone resets the reference and a wedged robot never backs
    off."""
    dig: DigConfig | None = None
    """How a robot without a kicker gets a ball moving that the line approach cannot
    (``server.sim.dig``); None: the line approach only."""

    def __post_init__(self) -> None:
        for name in ("max_speed_mps", "charge_speed_mps", "max_accel_mps2", "wheel_track_m"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"firmware.{name} must be a positive finite number, got {value!r}")
        if self.watchdog_ns <= 0:
            raise ValueError(f"firmware.watchdog_ns must be positive, got {self.watchdog_ns}")
        if self.home_goal_sign not in (-1.0, 1.0):
            raise ValueError(f"firmware.home_goal_sign must be -1 or 1, got {self.home_goal_sign}")


def _navigation_args(cfg: FirmwareConfig) -> tuple[float, ...]:
    """The navigation kernel's fixed arguments: radii, field size and the forbidden area."""
    fld = cfg.field
    if cfg.may_enter_goal_area:
        area_x0, area_x1 = 0.0, 0.0
    else:
        inner = fld.half_length_m - cfg.goal_area_depth_m
        area_x0, area_x1 = (
            (-fld.half_length_m - 1.0, -inner)
            if cfg.home_goal_sign < 0
            else (inner, fld.half_length_m + 1.0)
        )
    return (
        cfg.avoid_radius_m,
        cfg.clearance_m,
        fld.half_length_m,
        fld.half_width_m,
        area_x0,
        area_x1,
        cfg.goal_area_half_width_m,
        cfg.lookahead_m,
    )


@functools.cache
def _others(n: int, m: int) -> npt.NDArray[np.intp]:
    """Row i: the indices of every robot but i, then of every opponent (n robots, m opponents)."""
    rows = [[j for j in range(n) if j != i] + list(range(n, n + m)) for i in range(n)]
    return np.array(rows, dtype=np.intp).reshape(n, n - 1 + m)


@dataclass(frozen=True, slots=True)
class FramePoints:
    """A frame's robots and opponents as each robot's obstacles (x, y, radius in metres),
    worked out once for every robot that hears the broadcast."""

    radii_m: tuple[float, float]
    """The team-mate and opponent radii the rows carry."""
    everyone: npt.NDArray[np.float64]
    """(n + m, 3): every robot of the frame, then every opponent."""
    others: dict[int, npt.NDArray[np.float64]]
    """Per robot id of the frame: ``everyone`` without that robot's own row."""

    @classmethod
    def of(cls, frame: RadioFrame, teammate_m: float, opponent_m: float) -> FramePoints:
        n, m = len(frame.robots), len(frame.opponents_mm)
        everyone = np.empty((n + m, 3), dtype=np.float64)
        if n:
            everyone[:n, :2] = [(e.x_mm, e.y_mm) for e in frame.robots]
        if m:
            everyone[n:, :2] = frame.opponents_mm
        everyone[:, :2] *= 0.001
        everyone[:n, 2] = teammate_m
        everyone[n:, 2] = opponent_m
        others: dict[int, npt.NDArray[np.float64]] = {}
        if n:
            stacked = everyone[_others(n, m)]
            others = {e.id: stacked[i] for i, e in enumerate(frame.robots)}
        return cls((teammate_m, opponent_m), everyone, others)

    def obstacles(self, robot_id: int) -> npt.NDArray[np.float64]:
        """What robot ``robot_id`` steers around: everyone but itself."""
        rows = self.others.get(robot_id, self.everyone)
        return rows if len(rows) else _NO_OBSTACLES


class WheelCommand(NamedTuple):
    """What the firmware asks of the motors for the next control period (a NamedTuple: one
    per robot per control tick)."""

    left_mps: float
    right_mps: float
    kick: bool = False
    kick_speed_mps: float | None = None
    """How hard to kick (None: full power)."""


class Firmware:
    """One robot's firmware. ``receive`` takes valid decoded frames; ``update`` drives."""

    def __init__(self, robot_id: int, config: FirmwareConfig = FirmwareConfig()) -> None:
        if isinstance(robot_id, bool) or not isinstance(robot_id, int) or not 0 <= robot_id < 256:
            raise ValueError(f"robot id must be an integer in [0, 255], got {robot_id!r}")
        self.robot_id = robot_id
        self.config = config
        self._nav_args = _navigation_args(config)
        own = config.avoid_radius_m
        self._teammate_radius_m = (
            own if config.teammate_radius_m is None else config.teammate_radius_m
        )
        self._opponent_radius_m = (
            own if config.opponent_radius_m is None else config.opponent_radius_m
        )
        self._command = Command.HALT
        self._target = (0.0, 0.0)
        self._goto_target = (0.0, 0.0)
        self._halt_all = False
        self._last_valid_ns: int | None = None
        self._now_ns = 0
        """The latest time seen (receive or update), for ``active_command``."""
        self._update_ns: int | None = None
        """When ``update`` last ran: dead reckoning and the ramps integrate from there."""
        self._pose: tuple[float, float, float] | None = None
        self._history: deque[tuple[int, float, float, float]] = deque()
        """Odometry poses by time, for ``pose_delay_ns`` (empty when that is 0)."""
        self._odometry = (0.0, 0.0, 0.0)
        self._v_mps = 0.0
        self._w_rad_s = 0.0
        self._wants_motion = False
        self._obstacles = _NO_OBSTACLES
        self._ball: tuple[float, float] | None = None
        self._ball_v = (0.0, 0.0)
        self._ball_seen_ns = 0
        self._ball_t_ms: int | None = None
        self._charging = False
        self._kick_speed: float | None = None
        self._progress_ref: tuple[int, float, float, float] | None = None
        self._backoff_until_ns = 0
        self._backoff_sign = 1.0
        self._still = StillBall(config.dig.still_m if config.dig is not None else 0.05)

    @property
    def obstacle_radii_m(self) -> tuple[float, float]:
        """The circles team-mates and opponents count as (``FramePoints.of``'s radii)."""
        return (self._teammate_radius_m, self._opponent_radius_m)

    def designate_keeper(self, keeper: bool) -> None:
        """Let this robot into its own goal area, or keep it out: the team's keeper is the one
        robot the rules let in, and a team may name another (the league's game controller takes a
        new keeper id), as reallocation does when the goalie fails."""
        if keeper is self.config.may_enter_goal_area:
            return
        self.config = replace(self.config, may_enter_goal_area=keeper)
        self._nav_args = _navigation_args(self.config)
        self._goto_target = self._clamp_target(*self._target)

    # --- the radio side ----------------------------------------------------------------------

    def receive(self, frame: RadioFrame, now_ns: int, points: FramePoints | None = None) -> None:
        """Take a valid decoded frame: this robot's entry, its pose, the others, HALT_ALL.

        ``points`` is the frame's ``FramePoints`` when the caller has them (one per broadcast).
        A frame without an entry for this robot carries no command for it, so it does not feed
        the watchdog (the robot keeps its last command until the watchdog runs out).
        """
        self._now_ns = max(self._now_ns, now_ns)
        self._halt_all = frame.halt_all
        self._update_ball(frame, now_ns)
        entry = frame.entry(self.robot_id)
        radii = (self._teammate_radius_m, self._opponent_radius_m)
        if points is None or points.radii_m != radii:
            points = FramePoints.of(frame, *radii)
        self._obstacles = points.obstacles(self.robot_id)
        if entry is None:
            return
        self._command = entry.cmd
        self._target = (entry.target_x_mm / 1000.0, entry.target_y_mm / 1000.0)
        self._goto_target = self._clamp_target(*self._target)
        # Vision's pose replaces the dead-reckoned one (the paper's correction of odometry).
        seen = (entry.x_mm / 1000.0, entry.y_mm / 1000.0, entry.theta_mrad / 1000.0)
        self._pose = self._corrected(seen, now_ns) if self.config.pose_delay_ns else seen
        self._last_valid_ns = now_ns
        # What vision saw, not the pose moved on by odometry: wheels turning against a block
        # move the odometry, so the corrected pose would show progress that is not there.
        self._check_stall(now_ns, seen)

    def _corrected(
        self, seen: tuple[float, float, float], now_ns: int
    ) -> tuple[float, float, float]:
        """The vision pose moved on by the odometry since it was taken (``pose_delay_ns`` ago)."""
        then_ns = now_ns - self.config.pose_delay_ns
        history = self._history
        while len(history) > 1 and history[1][0] <= then_ns:
            history.popleft()
        if not history or history[0][0] > then_ns:
            return seen
        _, ox, oy, oth = history[0]
        x, y, th = self._odometry
        # The motion since then, in the old pose's frame, replayed from the seen pose.
        c, s = math.cos(oth), math.sin(oth)
        fx, fy = c * (x - ox) + s * (y - oy), -s * (x - ox) + c * (y - oy)
        c2, s2 = math.cos(seen[2]), math.sin(seen[2])
        return (
            seen[0] + c2 * fx - s2 * fy,
            seen[1] + s2 * fx + c2 * fy,
            wrap_angle(seen[2] + th - oth),
        )

    def _check_stall(self, now_ns: int, seen: tuple[float, float, float]) -> None:
        """Stall detection: asked to move for 2.5 s, vision shows no progress: back off briefly.

        Real drives see this as motor current with no encoder motion; without it two robots
        wedged corner to corner would stay locked for ever, where the paper saw them only
        "temporarily deadlocked".
        """
        x, y, th = seen
        ref = self._progress_ref
        if not self._wants_motion or now_ns < self._backoff_until_ns:
            self._progress_ref = None
            return
        if (
            ref is None
            or math.hypot(x - ref[1], y - ref[2]) > self.config.stall_move_m
            or abs(wrap_angle(th - ref[3])) > self.config.stall_turn_rad
        ):
            self._progress_ref = (now_ns, x, y, th)
        elif now_ns - ref[0] > self.config.stall_ns:
            self._backoff_until_ns = now_ns + self.config.backoff_ns
            self._backoff_sign = -self._backoff_sign
            self._progress_ref = None
            self._charging = False

    def _update_ball(self, frame: RadioFrame, now_ns: int) -> None:
        if frame.ball_mm is None:
            self._ball = None
            self._ball_t_ms = None
            self._still.lost()
            return
        bx, by = frame.ball_mm[0] / 1000.0, frame.ball_mm[1] / 1000.0
        self._still.see(bx, by, now_ns)
        if self._ball is not None and self._ball_t_ms is not None:
            dt_s = ((frame.t_ms - self._ball_t_ms) % (1 << 32)) / 1000.0
            if 0.0 < dt_s < 0.5:
                # Smoothed, since vision noise over a 30 ms gap is a large velocity error.
                ox, oy = self._ball
                vx, vy = (bx - ox) / dt_s, (by - oy) / dt_s
                self._ball_v = (
                    0.5 * self._ball_v[0] + 0.5 * vx,
                    0.5 * self._ball_v[1] + 0.5 * vy,
                )
            else:
                self._ball_v = (0.0, 0.0)
        self._ball = (bx, by)
        self._ball_t_ms = frame.t_ms
        self._ball_seen_ns = now_ns

    def watchdog_expired(self, now_ns: int) -> bool:
        """True when no valid frame for this robot arrived in the last 300 ms (or ever)."""
        if self._last_valid_ns is None:
            return True
        return now_ns - self._last_valid_ns > self.config.watchdog_ns

    @property
    def active_command(self) -> Command:
        """The command being obeyed as of the last receive/update: HALT on watchdog or HALT_ALL."""
        if self._halt_all or self.watchdog_expired(self._now_ns):
            return Command.HALT
        return self._command

    @property
    def wants_motion(self) -> bool:
        """Whether the last update asked to move (the metrics' "motion intent")."""
        return self._wants_motion

    def ball_estimate(self, now_ns: int) -> tuple[float, float]:
        if self._ball is None:
            return (0.0, 0.0)
        age_ns = now_ns - self._ball_seen_ns + self.config.pose_delay_ns
        dt_s = min(max(age_ns / 1e9, 0.0), 0.3 + self.config.pose_delay_ns / 1e9)
        return (self._ball[0] + self._ball_v[0] * dt_s, self._ball[1] + self._ball_v[1] * dt_s)

    # --- the motor side ----------------------------------------------------------------------

    def update(self, now_ns: int) -> WheelCommand:
        """Dead-reckon to ``now_ns``, decide, and return the wheel speeds (and kicker) to hold."""
        cfg = self.config
        last = now_ns if self._update_ns is None else self._update_ns
        dt_s = min(max((now_ns - last) / 1e9, 0.0), 0.1)
        self._update_ns = now_ns
        self._now_ns = max(self._now_ns, now_ns)
        if self._pose is not None and dt_s > 0.0:
            self._pose = self._dead_reckoned(self._pose, dt_s)
        if cfg.pose_delay_ns:
            # Odometry alone, never corrected, so "the motion since" holds no past correction.
            self._odometry = self._dead_reckoned(self._odometry, dt_s)
            self._history.append((now_ns, *self._odometry))
            if len(self._history) > 64:
                self._history.popleft()
        command = self.active_command
        v_des, w_des, kick = 0.0, 0.0, False
        self._kick_speed = None
        if command is not Command.HALT and now_ns < self._backoff_until_ns:
            v_des, w_des = -0.3, 2.0 * self._backoff_sign
        elif self._pose is not None and command is Command.GOTO:
            self._charging = False
            v_des, w_des = self._goto(self._goto_target, stop=True)
        elif self._pose is not None and command is Command.KICK and self._ball is not None:
            v_des, w_des, kick = self._kick(now_ns)
        else:
            self._charging = False
        self._wants_motion = abs(v_des) > 0.02 or abs(w_des) > 0.3
        # Ramps: the servo loops accelerate within the motors' (and wheels') limits; a halt is
        # the same ramp down, which is what makes it smooth.
        dv = cfg.max_accel_mps2 * dt_s
        dw = cfg.max_turn_accel_rad_s2 * dt_s
        self._v_mps += min(max(v_des - self._v_mps, -dv), dv)
        self._w_rad_s += min(max(w_des - self._w_rad_s, -dw), dw)
        half = 0.5 * self._w_rad_s * cfg.wheel_track_m
        return WheelCommand(self._v_mps - half, self._v_mps + half, kick, self._kick_speed)

    def _dead_reckoned(
        self, pose: tuple[float, float, float], dt_s: float
    ) -> tuple[float, float, float]:
        """``pose`` moved on by the wheel speeds held for ``dt_s`` (midpoint heading)."""
        x, y, th = pose
        mid = th + 0.5 * self._w_rad_s * dt_s
        return (
            x + self._v_mps * math.cos(mid) * dt_s,
            y + self._v_mps * math.sin(mid) * dt_s,
            wrap_angle(th + self._w_rad_s * dt_s),
        )

    def _clamp_target(self, x_m: float, y_m: float) -> tuple[float, float]:
        cfg, fld = self.config, self.config.field
        margin = cfg.avoid_radius_m
        x_m = min(max(x_m, -fld.half_length_m + margin), fld.half_length_m - margin)
        y_m = min(max(y_m, -fld.half_width_m + margin), fld.half_width_m - margin)
        if not cfg.may_enter_goal_area and abs(y_m) < cfg.goal_area_half_width_m + margin:
            edge = cfg.home_goal_sign * (fld.half_length_m - cfg.goal_area_depth_m - margin)
            if (x_m - edge) * cfg.home_goal_sign > 0:
                x_m = edge
        return (x_m, y_m)

    def _steer(self, heading_rad: float, speed_mps: float) -> tuple[float, float]:
        """Forward-only heading control: turn towards the heading, slowing while misaligned."""
        assert self._pose is not None
        cfg = self.config
        err = wrap_angle(heading_rad - self._pose[2])
        w = min(
            max(cfg.heading_gain_per_s * err, -cfg.max_turn_rate_rad_s), cfg.max_turn_rate_rad_s
        )
        align = math.cos(err)
        v = speed_mps * align * align if abs(err) < 1.2 else 0.0
        return v, w

    def _goto(
        self, goal: tuple[float, float], *, stop: bool, avoid_ball: bool = False
    ) -> tuple[float, float]:
        assert self._pose is not None
        cfg = self.config
        x, y, th = self._pose
        dist = math.hypot(goal[0] - x, goal[1] - y)
        if stop and dist < cfg.arrive_tolerance_m:
            return 0.0, 0.0
        obstacles = self._obstacles
        if avoid_ball and self._ball is not None:
            bx, by = self._ball
            ball_row = np.array([[bx, by, cfg.ball_radius_m + 0.04]], dtype=np.float64)
            obstacles = np.concatenate((obstacles, ball_row)) if obstacles.size else ball_row
        heading, worst = choose_heading(x, y, th, goal[0], goal[1], obstacles, *self._nav_args)
        speed = cfg.max_speed_mps
        if stop:
            speed = min(speed, math.sqrt(2.0 * 0.6 * cfg.max_accel_mps2 * dist) + 0.05)
        if worst < cfg.clearance_m:
            speed *= min(max(worst / cfg.clearance_m, 0.3), 1.0)
        return self._steer(heading, speed)

    def _approach_direction(
        self, bx: float, by: float, tx: float, ty: float
    ) -> tuple[float, float]:
        """The unit direction to drive the ball in: towards the target, or the nearest turn of
        it (up to 90 degrees) whose spot behind the ball is free of robots and walls.
        """
        cfg, fld = self.config, self.config.field
        base = math.atan2(ty - by, tx - bx) if math.hypot(tx - bx, ty - by) > 1e-6 else 0.0
        return approach_direction(
            bx,
            by,
            base,
            cfg.robot_front_m + cfg.ball_radius_m + 0.03,
            2.0 * cfg.avoid_radius_m - 0.04,
            self._obstacles,
            fld.half_length_m,
            fld.half_width_m,
            cfg.avoid_radius_m + 0.005,
        )

    def _kick(self, now_ns: int) -> tuple[float, float, bool]:
        """Get behind the ball on the line to the target, then drive through it (paper §3.3)."""
        assert self._pose is not None
        cfg = self.config
        x, y, th = self._pose
        bx, by = self.ball_estimate(now_ns)
        # Lead a moving ball by the time it takes to get there ("move faster than the ball").
        lead_s = min(math.hypot(bx - x, by - y) / cfg.max_speed_mps, 1.0)
        bx += self._ball_v[0] * lead_s
        by += self._ball_v[1] * lead_s
        tx, ty = self._target
        wall = None
        if cfg.dig is not None:
            dug = self._dig(cfg.dig, now_ns, bx, by, tx, ty)
            if dug is not None:
                return dug
            wall = along_wall(
                bx,
                by,
                tx,
                ty,
                cfg.field,
                cfg.dig.wall_m,
                cfg.avoid_radius_m,
                cfg.robot_front_m + cfg.ball_radius_m + 0.03,
                cfg.home_goal_sign,
            )
        if wall is None:
            ux, uy = self._approach_direction(bx, by, tx, ty)
        else:
            # Against a wall: the line runs along it, offset so the robot's centre keeps off
            # the wall and the ball meets the side of its front face.
            bx, by, ux, uy = wall
        rx, ry = x - bx, y - by
        along = rx * ux + ry * uy
        lateral = rx * uy - ry * ux
        line_heading = math.atan2(uy, ux)
        heading_err = abs(wrap_angle(line_heading - th))
        contact = cfg.robot_front_m + cfg.ball_radius_m
        if self._charging:
            if along > 0.0 or abs(lateral) > 0.07 or heading_err > 0.7 or along < -contact - 0.25:
                self._charging = False
        elif (
            -contact - 0.15 < along < -contact + 0.03
            and abs(lateral) < 0.045
            and heading_err < 0.45
        ):
            self._charging = True
        if self._charging:
            # Steer at a point beyond the ball on the line, so the robot arrives facing along
            # it (the kicker sends the ball where the robot faces).
            px, py = bx + ux * 0.15, by + uy * 0.15
            v, w = self._steer(math.atan2(py - y, px - x), cfg.charge_speed_mps)
            ahead = (bx - x) * math.cos(th) + (by - y) * math.sin(th)
            side = -(bx - x) * math.sin(th) + (by - y) * math.cos(th)
            kick = (
                cfg.kicker
                and ahead <= contact + cfg.kick_reach_m + 0.01
                and abs(side) < 0.04
                and heading_err < 0.2
            )
            if kick and cfg.kick_to_distance:
                # Kick *to* the target: enough speed to roll there and 30 % beyond.
                reach_m = 1.3 * math.hypot(tx - bx, ty - by)
                self._kick_speed = math.sqrt(2.0 * cfg.ball_rolling_decel_mps2 * reach_m) + 0.2
            return max(v, 0.1), w, kick
        if along > -0.6 * contact:
            # Beside or in front of the ball: first to a point level with it on our side, so
            # the way round never runs through the ball.
            side = math.copysign(contact + 0.07, lateral)
            # Without a kicker the level point lies clearly behind the ball: one 6 cm back can
            # be "arrived at" (within 3 cm) still beside the ball, where the robot would then
            # turn on the spot for ever.
            level = 0.06 if cfg.dig is None else 0.10
            aim = (bx + uy * side - ux * level, by - ux * side - uy * level)
        else:
            back = contact + 0.03 + min(0.5 * abs(lateral), 0.25)
            aim = (bx - ux * back, by - uy * back)
        aim = self._clamp_target(*aim) if not self.config.may_enter_goal_area else aim
        if math.hypot(aim[0] - x, aim[1] - y) < 0.03:
            # On the spot behind the ball: turn to face along the line, then charge.
            v, w = self._steer(line_heading, 0.0)
            return 0.0, w, False
        to_aim_m = math.hypot(aim[0] - x, aim[1] - y)
        if wall is not None and to_aim_m < 0.25 and along < -0.6 * contact:
            # The last stretch to a spot by the wall, driven straight: the navigation's wall
            # clearance would rather turn along the wall than arrive within 4 cm of it.
            speed = min(cfg.max_speed_mps, math.sqrt(2.0 * 0.6 * cfg.max_accel_mps2 * to_aim_m))
            v, w = self._steer(math.atan2(aim[1] - y, aim[0] - x), speed + 0.05)
            return v, w, False
        v, w = self._goto(aim, stop=True, avoid_ball=along > -contact - 0.02 or abs(lateral) > 0.05)
        return v, w, False

    def _dig(
        self, dig: DigConfig, now_ns: int, bx: float, by: float, tx: float, ty: float
    ) -> tuple[float, float, bool] | None:
        """A ball the line approach has left lying (``server.sim.dig``): drive plainly through
        it; None to keep to the line approach."""
        assert self._pose is not None
        x, y, _ = self._pose
        if self._still.still_ns(now_ns) < dig.still_ns or against_wall(
            bx, by, self.config.field, dig.wall_m
        ):
            # A ball against a wall has its line along the wall; driving at it would pin it.
            return None
        dx, dy = bx - x, by - y
        dist = math.hypot(dx, dy)
        if dist > dig.reach_m or dist < 1e-6:
            return None
        # Not towards our own goal: a drive that sends the ball away from the target must at
        # least send it up the field.
        to_target = (tx - bx) * dx + (ty - by) * dy
        if to_target < 0.0 and dx * self.config.home_goal_sign > 0.0:
            return None
        self._charging = False
        # Through the ball, still navigating round the others: the on-board navigation that
        # kept crowded '98 robots from "navigating closer to kick it" (§4.2) stays on.
        # The point beyond the ball kept inside the field: the navigation will not steer at a
        # point beyond a wall, which a ball near one would otherwise ask of it.
        beyond = self._clamp_target(bx + dx / dist * 0.15, by + dy / dist * 0.15)
        if dig.through_others:
            v, w = self._steer(
                math.atan2(beyond[1] - y, beyond[0] - x), self.config.charge_speed_mps
            )
            return max(v, 0.1), w, False
        v, w = self._goto(beyond, stop=False)
        return v, w, False

"""The simulated field in pymunk: walls, enterable goals, a rolling golf ball, robots and blocks.

Robots are differential-drive bodies driven through a kinematic "control body" by a pivot joint
and a gear joint whose force limits stand for the wheels' grip (pymunk's top-down tank recipe), so
pushing, wedging and locks come out of the solver rather than being scripted. Units: metres,
kilograms, seconds; the field frame of docs/conventions.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pymunk

from server.field import DEFAULT_FIELD, FieldSpec
from server.sim.contacts import ContactTracker

GRAVITY_MPS2 = 9.81

# Collision types (for contact tracking) and filter categories (for who hits what).
CT_WALL, CT_BALL, CT_HOME, CT_OPPONENT, CT_BLOCK = 1, 2, 3, 4, 5
_CAT_WALL, _CAT_GOAL_BAR, _CAT_BALL, _CAT_ROBOT = 0b0001, 0b0010, 0b0100, 0b1000
_FILTER_WALL = pymunk.ShapeFilter(categories=_CAT_WALL)
# The bar across each goal mouth stops robots (robot height) while the ball rolls under it.
_FILTER_GOAL_BAR = pymunk.ShapeFilter(categories=_CAT_GOAL_BAR, mask=_CAT_ROBOT)
_FILTER_BALL = pymunk.ShapeFilter(categories=_CAT_BALL, mask=_CAT_WALL | _CAT_ROBOT)
_FILTER_ROBOT = pymunk.ShapeFilter(categories=_CAT_ROBOT)


@dataclass(frozen=True, slots=True)
class PhysicsConfig:
    """Physical constants of the simulated field (docs/simulator.md says where each comes from)."""

    field: FieldSpec = DEFAULT_FIELD
    dt_s: float = 0.01
    robot_size_m: float = 0.15
    robot_mass_kg: float = 1.5
    wheel_track_m: float = 0.12
    grip_mu: float = 0.5
    """Tyre-on-carpet friction: the wheels push (and resist being pushed) with at most mu*m*g."""
    ball_radius_m: float = 0.02135
    ball_mass_kg: float = 0.046
    rolling_decel_mps2: float = 0.4
    """Rolling resistance of a golf ball on carpet as a constant deceleration (mu_r * g)."""
    ball_elasticity: float = 0.75
    wall_elasticity: float = 0.8
    """Restitutions multiply in pymunk: ball-wall 0.6, ball-robot 0.225, robot-wall 0.24."""
    robot_elasticity: float = 0.3
    kick_speed_mps: float = 1.8
    kick_reach_m: float = 0.03
    """How far beyond the robot's front face the ball's near edge may be for the kicker to hit."""
    kick_half_width_m: float = 0.05
    kick_recharge_s: float = 0.5
    wall_thickness_m: float = 0.05
    corner_panel_m: float = 0.0
    """The legs of the triangular panel in each corner (0: square corners). The small-size
    regulations of the paper's time put one 3 cm along each wall "to avoid balls getting
    stuck"."""
    iterations: int = 10
    collision_slop_m: float = 0.0005

    def __post_init__(self) -> None:
        for name in (
            "dt_s",
            "robot_size_m",
            "robot_mass_kg",
            "wheel_track_m",
            "grip_mu",
            "ball_radius_m",
            "ball_mass_kg",
            "kick_speed_mps",
            "wall_thickness_m",
            "collision_slop_m",
        ):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"physics.{name} must be a positive finite number, got {value!r}")
        if not (math.isfinite(self.corner_panel_m) and 0.0 <= self.corner_panel_m <= 0.3):
            raise ValueError(
                f"physics.corner_panel_m must be in [0, 0.3] m, got {self.corner_panel_m!r}"
            )
        if self.dt_s > 0.02:
            raise ValueError(f"physics.dt_s must be at most 0.02 s, got {self.dt_s}")
        if not 1 <= self.iterations <= 100:
            raise ValueError(f"physics.iterations must be in [1, 100], got {self.iterations}")

    @property
    def max_grip_force_n(self) -> float:
        return self.grip_mu * self.robot_mass_kg * GRAVITY_MPS2


@dataclass(frozen=True, slots=True)
class Pose:
    x_m: float
    y_m: float
    theta_rad: float
    vx_mps: float = 0.0
    vy_mps: float = 0.0


class _Robot:
    """One driven robot: its body, shape and the kinematic body its wheels drag it towards."""

    __slots__ = ("body", "control", "gear", "last_kick_s", "parked", "pivot", "shape")

    def __init__(self, space: pymunk.Space, config: PhysicsConfig, collision_type: int) -> None:
        size = config.robot_size_m
        moment = pymunk.moment_for_box(config.robot_mass_kg, (size, size))
        self.body = pymunk.Body(config.robot_mass_kg, moment)
        # A small corner radius keeps corners from snagging unphysically on each other.
        corner_m = 0.005
        self.shape = pymunk.Poly.create_box(
            self.body, (size - 2 * corner_m, size - 2 * corner_m), corner_m
        )
        self.shape.elasticity = config.robot_elasticity
        self.shape.friction = 0.4
        self.shape.collision_type = collision_type
        self.shape.filter = _FILTER_ROBOT
        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.pivot = pymunk.PivotJoint(self.control, self.body, (0, 0), (0, 0))
        self.pivot.max_bias = 0.0  # velocity control only: no position correction
        self.pivot.max_force = config.max_grip_force_n
        self.gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        self.gear.max_bias = 0.0
        # Turning torque: each wheel's grip acting at half the track.
        self.gear.max_force = config.max_grip_force_n * config.wheel_track_m / 2.0
        self.last_kick_s = -math.inf
        self.parked = False
        space.add(self.body, self.shape, self.control, self.pivot, self.gear)


class Physics:
    """The pymunk world. Home robots, opponent robots and blocks are addressed by index."""

    def __init__(self, config: PhysicsConfig = PhysicsConfig()) -> None:
        self.config = config
        self.space = pymunk.Space()
        self.space.iterations = config.iterations
        # pymunk's default slop (0.1) assumes pixels; in metres it would let bodies sink 10 cm.
        self.space.collision_slop = config.collision_slop_m
        self.time_s = 0.0
        self._build_walls()
        self.ball = pymunk.Body(
            config.ball_mass_kg,
            pymunk.moment_for_circle(config.ball_mass_kg, 0, config.ball_radius_m),
        )
        ball_shape = pymunk.Circle(self.ball, config.ball_radius_m)
        ball_shape.elasticity = config.ball_elasticity
        ball_shape.friction = 0.2
        ball_shape.collision_type = CT_BALL
        ball_shape.filter = _FILTER_BALL
        self.space.add(self.ball, ball_shape)
        self.home: list[_Robot] = []
        self.opponents: list[_Robot] = []
        self.blocks: list[pymunk.Body] = []
        self._block_xy: list[tuple[float, float]] = []
        self.contacts = ContactTracker()
        for other in (CT_HOME, CT_OPPONENT, CT_BLOCK):
            self.space.on_collision(
                CT_HOME, other, begin=self.contacts.begin, separate=self.contacts.separate
            )

    def _build_walls(self) -> None:
        cfg, fld = self.config, self.config.field
        hl, hw, hg, depth, r = (
            fld.half_length_m,
            fld.half_width_m,
            fld.goal_width_m / 2.0,
            fld.goal_depth_m,
            cfg.wall_thickness_m,
        )
        # Centre lines sit one radius outside the boundary, so inner faces are on it.
        segments = [((-hl - r, -hw - r), (hl + r, -hw - r)), ((-hl - r, hw + r), (hl + r, hw + r))]
        nets: list[tuple[tuple[float, float], tuple[float, float]]] = []
        for sx in (-1.0, 1.0):
            x = sx * (hl + r)
            segments += [((x, hg + r), (x, hw + r)), ((x, -hw - r), (x, -hg - r))]
            back = sx * (hl + depth + r)
            nets += [
                ((x, hg + r), (back, hg + r)),
                ((x, -hg - r), (back, -hg - r)),
                ((back, -hg - r), (back, hg + r)),
            ]
        static = self.space.static_body
        for a, b in segments + nets:
            wall = pymunk.Segment(static, a, b, r)
            # A goal's net soaks up the ball instead of bouncing it back out.
            wall.elasticity = cfg.wall_elasticity if (a, b) in segments else 0.1
            wall.friction = 0.3
            wall.collision_type = CT_WALL
            wall.filter = _FILTER_WALL
            self.space.add(wall)
        panel = cfg.corner_panel_m
        for sx, sy in ((-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)) if panel > 0 else ():
            corner = (sx * hl, sy * hw)
            triangle = [corner, (sx * (hl - panel), sy * hw), (sx * hl, sy * (hw - panel))]
            shape = pymunk.Poly(static, triangle)
            shape.elasticity = cfg.wall_elasticity
            shape.friction = 0.3
            shape.collision_type = CT_WALL
            shape.filter = _FILTER_WALL
            self.space.add(shape)
        for sx in (-1.0, 1.0):
            x = sx * (hl + r)
            bar = pymunk.Segment(static, (x, -hg - r), (x, hg + r), r)
            bar.collision_type = CT_WALL
            bar.filter = _FILTER_GOAL_BAR
            self.space.add(bar)

    # --- population --------------------------------------------------------------------------

    def add_home_robot(self, x_m: float, y_m: float, theta_rad: float) -> int:
        robot = _Robot(self.space, self.config, CT_HOME)
        self.home.append(robot)
        self.contacts.register(robot.shape, len(self.home) - 1)
        self._place(robot, x_m, y_m, theta_rad)
        return len(self.home) - 1

    def add_opponent_robot(self, x_m: float, y_m: float, theta_rad: float) -> int:
        robot = _Robot(self.space, self.config, CT_OPPONENT)
        self.opponents.append(robot)
        self.contacts.register_other(robot.shape)
        self._place(robot, x_m, y_m, theta_rad)
        return len(self.opponents) - 1

    def add_block(self, x_m: float, y_m: float, theta_rad: float = 0.0) -> int:
        """A stationary robot-sized block (the paper's blocks of wood)."""
        body = pymunk.Body(body_type=pymunk.Body.STATIC)
        body.position = (x_m, y_m)
        body.angle = theta_rad
        size = self.config.robot_size_m
        shape = pymunk.Poly.create_box(body, (size, size))
        shape.elasticity = self.config.robot_elasticity
        shape.friction = 0.4
        shape.collision_type = CT_BLOCK
        shape.filter = _FILTER_ROBOT
        self.space.add(body, shape)
        self.blocks.append(body)
        # Static bodies never move: read the position once (pymunk reads are slow, and vision
        # and the metrics ask for every block at every frame).
        p = body.position
        self._block_xy.append((p.x, p.y))
        self.contacts.register_other(shape)
        return len(self.blocks) - 1

    # --- state -------------------------------------------------------------------------------

    @staticmethod
    def _place(robot: _Robot, x_m: float, y_m: float, theta_rad: float) -> None:
        robot.parked = False
        for body in (robot.body, robot.control):
            body.position = (x_m, y_m)
            body.angle = theta_rad
            body.velocity = (0.0, 0.0)
            body.angular_velocity = 0.0

    def teleport_home(self, index: int, x_m: float, y_m: float, theta_rad: float) -> None:
        self._place(self.home[index], x_m, y_m, theta_rad)
        self.space.reindex_shapes_for_body(self.home[index].body)

    def teleport_opponent(self, index: int, x_m: float, y_m: float, theta_rad: float) -> None:
        self._place(self.opponents[index], x_m, y_m, theta_rad)
        self.space.reindex_shapes_for_body(self.opponents[index].body)

    def teleport_ball(
        self, x_m: float, y_m: float, vx_mps: float = 0.0, vy_mps: float = 0.0
    ) -> None:
        self.ball.position = (x_m, y_m)
        self.ball.velocity = (vx_mps, vy_mps)
        self.ball.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(self.ball)

    def ball_xy(self) -> tuple[float, float]:
        """(x_m, y_m) of the ball (the referee's question at every step)."""
        p = self.ball.position
        return (p.x, p.y)

    def ball_state(self) -> tuple[float, float, float, float]:
        """(x_m, y_m, vx_mps, vy_mps) of the ball."""
        p, v = self.ball.position, self.ball.velocity
        return (p.x, p.y, v.x, v.y)

    @staticmethod
    def _pose(body: pymunk.Body) -> Pose:
        p, v = body.position, body.velocity
        return Pose(p.x, p.y, body.angle, v.x, v.y)

    @staticmethod
    def _state(body: pymunk.Body) -> tuple[float, float, float, float, float]:
        p, v = body.position, body.velocity
        return (p.x, p.y, body.angle, v.x, v.y)

    def home_state(self, index: int) -> tuple[float, float, float, float, float]:
        """(x_m, y_m, theta_rad, vx_mps, vy_mps) of a home robot, without building a Pose."""
        return self._state(self.home[index].body)

    def opponent_state(self, index: int) -> tuple[float, float, float, float, float]:
        return self._state(self.opponents[index].body)

    def home_pose(self, index: int) -> Pose:
        return self._pose(self.home[index].body)

    def opponent_pose(self, index: int) -> Pose:
        return self._pose(self.opponents[index].body)

    def block_xy(self, index: int) -> tuple[float, float]:
        return self._block_xy[index]

    # --- actuation ---------------------------------------------------------------------------

    def drive_home(self, index: int, left_mps: float, right_mps: float) -> None:
        self._drive(self.home[index], left_mps, right_mps)

    def drive_opponent(self, index: int, left_mps: float, right_mps: float) -> None:
        self._drive(self.opponents[index], left_mps, right_mps)

    def _drive(self, robot: _Robot, left_mps: float, right_mps: float) -> None:
        """Set the wheel speeds the servo loops hold; the grip limits decide what happens."""
        if left_mps == right_mps == 0.0 and robot.parked:
            return  # already holding still; skip the (slow) attribute writes
        robot.parked = left_mps == right_mps == 0.0
        speed = 0.5 * (left_mps + right_mps)
        angle = robot.body.angle
        robot.control.velocity = (speed * math.cos(angle), speed * math.sin(angle))
        robot.control.angular_velocity = (right_mps - left_mps) / self.config.wheel_track_m

    def kick_home(self, index: int, speed_mps: float | None = None) -> bool:
        return self._kick(self.home[index], speed_mps)

    def kick_opponent(self, index: int, speed_mps: float | None = None) -> bool:
        return self._kick(self.opponents[index], speed_mps)

    def _kick(self, robot: _Robot, speed_mps: float | None) -> bool:
        """Fire the kicker: the ball leaves at ``speed_mps`` (at most the kicker's full speed,
        the default) if it is in front and within reach.
        """
        cfg = self.config
        if self.time_s - robot.last_kick_s < cfg.kick_recharge_s:
            return False
        body = robot.body
        c, s = math.cos(body.angle), math.sin(body.angle)
        dx = self.ball.position.x - body.position.x
        dy = self.ball.position.y - body.position.y
        ahead = dx * c + dy * s
        side = -dx * s + dy * c
        front = cfg.robot_size_m / 2.0
        if not (front <= ahead <= front + cfg.ball_radius_m + cfg.kick_reach_m):
            return False
        if abs(side) > cfg.kick_half_width_m:
            return False
        robot.last_kick_s = self.time_s
        along = body.velocity.x * c + body.velocity.y * s
        power = cfg.kick_speed_mps if speed_mps is None else min(speed_mps, cfg.kick_speed_mps)
        speed = max(power, 0.0) + max(along, 0.0)
        self.ball.velocity = (speed * c, speed * s)
        return True

    def step(self) -> None:
        """Advance one fixed step; the ball's rolling resistance is applied first."""
        dt = self.config.dt_s
        v = self.ball.velocity
        speed = math.hypot(v.x, v.y)
        loss = self.config.rolling_decel_mps2 * dt
        if speed <= loss:
            if speed > 0.0:
                self.ball.velocity = (0.0, 0.0)
        else:
            scale = 1.0 - loss / speed
            self.ball.velocity = (v.x * scale, v.y * scale)
        self.contacts.time_s = self.time_s
        self.space.step(dt)
        self.time_s += dt

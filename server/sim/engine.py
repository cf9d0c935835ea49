"""One simulated match, step by step: physics, truth vision, planning, radio bytes, firmware.

The host side turns each Plan into radio frame v1 bytes (``frame_from_plan`` and ``encode``);
the robots' side decodes them with ``FrameDecoder`` and hands every frame to each robot's
firmware, so every simulated match exercises the real codec. The referee stops the clock for
restarts, during which HALT_ALL frames hold the robots.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np

from server.radio.decoder import FrameDecoder
from server.radio.frame import RadioFrame, encode, frame_from_plan, halt_frame
from server.radio.link import wire_time_ns
from server.sim.firmware import Firmware, FirmwareConfig, FramePoints
from server.sim.metrics import LockRule, Metrics
from server.sim.opponents import BLOCK_LAYOUTS, CHASER_KICKOFF, LAYOUTS, ChaserTeam
from server.sim.physics import Physics, PhysicsConfig
from server.sim.referee import Event, Referee, RefereeConfig
from server.sim.restarts import HOME_KICKOFF, free_ball, kickoff
from server.world import Ball, HomeRobot, Opponent, Plan, RobotHealth, Role, WorldState

ROLES: tuple[Role, ...] = (
    Role.GOALIE,
    Role.DEFENDER,
    Role.LEFT_WING,
    Role.RIGHT_WING,
    Role.CENTRE,
)
PlanFn = Callable[[WorldState], Plan]


class _Truth(NamedTuple):
    """One instant's true state: ball (x, y, vx, vy), home (x, y, theta, vx, vy) per robot,
    and every opponent or block (x, y, vx, vy)."""

    ball: tuple[float, float, float, float]
    home: list[tuple[float, float, float, float, float]]
    others: list[tuple[float, float, float, float]]


@dataclass(frozen=True, slots=True)
class VisionConfig:
    """Ground-truth vision with Gaussian noise and a latency (rounded to whole frames), at
    ``fps`` frames a second (each frame at the first physics step at or after its time)."""

    noise_m: float = 0.002
    heading_noise_rad: float = 0.02
    latency_ms: float = 40.0
    fps: float = 25.0

    def __post_init__(self) -> None:
        if not (isinstance(self.fps, int | float) and 1.0 <= self.fps <= 100.0):
            raise ValueError(f"vision fps must be in [1, 100], got {self.fps!r}")
        for name in ("noise_m", "heading_noise_rad", "latency_ms"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ValueError(f"vision {name} must be a finite number >= 0, got {value!r}")
        if self.latency_ms > 1000:
            raise ValueError(f"vision latency must be at most 1000 ms, got {self.latency_ms}")


@dataclass(frozen=True, slots=True)
class RadioConfig:
    """The host-to-robot radio: ``baud`` 0 delivers each frame at once; otherwise a frame
    takes its bytes x 10 bits / baud on the air (8N1), and while the air is busy only the
    newest plan waits to go (as ``server.radio.link.SerialLink`` sends)."""

    baud: int = 0
    air_bytes: int = 0
    """0: a frame is on the air for its own length; else for this many bytes (the length of
    another system's packet carrying the same plan, e.g. the paper's, which it does not give).
    The robots still receive and decode the real frame v1 bytes."""

    def __post_init__(self) -> None:
        for name in ("baud", "air_bytes"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f"radio {name} must be an integer >= 0, got {value!r}")


@dataclass(frozen=True, slots=True)
class MatchConfig:
    opponents: str = "stationary"
    vision: VisionConfig = field(default_factory=VisionConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    firmware: FirmwareConfig = field(default_factory=FirmwareConfig)
    referee: RefereeConfig = field(default_factory=RefereeConfig)
    radio: RadioConfig = field(default_factory=RadioConfig)
    lock_rule: LockRule = field(default_factory=LockRule)
    """How the metrics count a locked robot (docs/simulator.md, "Metrics")."""
    control_every_steps: int = 4
    """The firmware's control loop every 4 physics steps: 25 Hz, once per radio frame; the
    physics' drive joints hold the wheel speeds in between (the robots' servo loops)."""
    start_jitter_m: float = 0.02

    def __post_init__(self) -> None:
        if self.opponents not in LAYOUTS:
            raise ValueError(f"unknown opponents {self.opponents!r}; choose from {list(LAYOUTS)}")
        value = self.control_every_steps
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 100:
            raise ValueError(f"control_every_steps must be an integer in [1, 100], got {value!r}")


class Match:
    """A match in progress. ``plan`` is the host's planner (None: frames come from outside)."""

    def __init__(self, config: MatchConfig, plan: PlanFn | None, rng: np.random.Generator) -> None:
        self.config = config
        self.plan_fn = plan
        self.rng = rng
        cfg = config
        self.field = cfg.physics.field
        self.physics = Physics(cfg.physics)
        self.referee = Referee(cfg.referee)
        self.metrics = Metrics(len(HOME_KICKOFF), rule=cfg.lock_rule, control_radius_m=0.15)
        self.decoder = FrameDecoder()
        self.dt_ns = round(cfg.physics.dt_s * 1e9)
        self.frame_ns = round(1e9 / cfg.vision.fps)
        self._next_frame_ns = 0
        self.frames_seen = 0
        """Vision frames so far; ``frames_sent`` counts radio frames that reached the robots."""
        self.frames_sent = 0
        self._air_free_ns = 0
        self._in_flight: tuple[int, bytes] | None = None
        self._waiting: tuple[int, bytes] | None = None
        self.step_index = 0
        self.now_ns = 0
        self.hold_s = 0.0
        self.seq = 0
        self.ball_out = 0
        self.kicks = 0
        self.kicks_on_goal = 0
        self.failed: set[int] = set()
        self.last_plan: Plan | None = None
        self.on_restart: Callable[[], None] | None = None
        self.events: list[tuple[float, Event]] = []
        self._seen: deque[WorldState] = deque()
        goalie_fw = _goalie_config(cfg.firmware)
        self.keeper = ROLES.index(Role.GOALIE)
        """The robot whose firmware may enter the goal area (``name_keeper``)."""
        self.firmware = [
            Firmware(i, goalie_fw if role is Role.GOALIE else cfg.firmware)
            for i, role in enumerate(ROLES)
        ]
        for x, y in HOME_KICKOFF:
            self.physics.add_home_robot(x, y, 0.0)
        for x, y in BLOCK_LAYOUTS.get(cfg.opponents, ()):
            self.physics.add_block(x, y)
        self.chaser: ChaserTeam | None = None
        self.opp_firmware: list[Firmware] = []
        if cfg.opponents == "chaser":
            self.chaser = ChaserTeam(self.field)
            opp_cfg = _mirrored(cfg.firmware)
            for i, (x, y) in enumerate(CHASER_KICKOFF):
                self.physics.add_opponent_robot(x, y, math.pi)
                self.opp_firmware.append(
                    Firmware(i, _goalie_config(opp_cfg) if i == 0 else opp_cfg)
                )
        self.kickoff(jitter_m=cfg.start_jitter_m)

    # --- restarts ----------------------------------------------------------------------------

    def kickoff(self, jitter_m: float = 0.0) -> None:
        """Ball on the centre spot, both teams on their kick-off spots, clock stopped."""
        kickoff(self.physics, self.rng, jitter_m, frozenset(self.failed), self.keeper)
        self._restarted()

    def free_ball(self) -> None:
        """Ball to the nearest free-ball spot; robots within 0.2 m of it are moved back."""
        bx, by, _, _ = self.physics.ball_state()
        free_ball(self.physics, self.referee.free_ball_spot(bx, by), self.field)
        self._restarted()

    def _restarted(self) -> None:
        self.referee.restarted()
        self._seen.clear()
        self.hold_s = self.config.referee.restart_hold_s
        if self.chaser is not None:
            self.chaser.reset()
        if self.on_restart is not None:
            self.on_restart()

    # --- the loop ----------------------------------------------------------------------------

    def step(self) -> None:
        """One physics step, with the vision/plan/radio and firmware ticks that fall on it."""
        cfg = self.config
        if self.now_ns >= self._next_frame_ns:
            self._next_frame_ns += self.frame_ns
            self._frame_tick()
        if self._in_flight is not None or self._waiting is not None:
            self._radio_tick()
        if self.step_index % cfg.control_every_steps == 0:
            self._control_tick()
        self.physics.step()
        self.step_index += 1
        self.now_ns += self.dt_ns
        dt_s = cfg.physics.dt_s
        if self.hold_s > 0.0:
            self.hold_s -= dt_s
            return
        bx, by = self.physics.ball_xy()
        event = self.referee.observe(bx, by, dt_s)
        if event is None:
            return
        self.events.append((self.referee.clock_s, event))
        if event is Event.GOAL_FOR:
            self.metrics.goals_for += 1
            self.kickoff()
        elif event is Event.GOAL_AGAINST:
            self.metrics.goals_against += 1
            self.kickoff()
        elif event is Event.FREE_BALL:
            self.metrics.free_balls += 1
            self.free_ball()
        else:
            self.ball_out += 1
            self.free_ball()

    def run_until(self, clock_s: float) -> None:
        """Play until the running clock reaches ``clock_s``."""
        while self.referee.clock_s < clock_s - 1e-9:
            self.step()

    def truth(self) -> WorldState:
        """The world as it is (no noise, no latency)."""
        return self._world(self._capture(), None)

    def _capture(self) -> _Truth:
        physics = self.physics
        home = [physics.home_state(i) for i in range(len(physics.home))]
        others = [(*physics.block_xy(i), 0.0, 0.0) for i in range(len(physics.blocks))]
        for i in range(len(physics.opponents)):
            x, y, _, vx, vy = physics.opponent_state(i)
            others.append((x, y, vx, vy))
        return _Truth(physics.ball_state(), home, others)

    def _world(self, truth: _Truth, noise: list[list[float]] | None) -> WorldState:
        """The world, with per-object (x, y, theta) noise rows added if given: ball first,
        then home robots, then opponents.
        """
        bx, by, bvx, bvy = truth.ball
        n = len(truth.home)
        if noise is None:
            noise = [[0.0, 0.0, 0.0]] * (1 + n + len(truth.others))
        ball = Ball(bx + noise[0][0], by + noise[0][1], bvx, bvy)
        home = tuple(
            HomeRobot(
                i, x + noise[1 + i][0], y + noise[1 + i][1], th + noise[1 + i][2], ROLES[i], vx, vy
            )
            for i, (x, y, th, vx, vy) in enumerate(truth.home)
        )
        opponents = tuple(
            Opponent(x + noise[1 + n + k][0], y + noise[1 + n + k][1], vx, vy)
            for k, (x, y, vx, vy) in enumerate(truth.others)
        )
        return WorldState(ball, home, opponents, self.field, self.now_ns)

    def _seen_world(self, truth: _Truth) -> WorldState:
        """What vision reports: truth plus noise, delayed by the configured latency."""
        vision = self.config.vision
        noise = None
        if vision.noise_m > 0 or vision.heading_noise_rad > 0:
            rows = 1 + len(truth.home) + len(truth.others)
            draws = self.rng.normal(0.0, 1.0, size=(rows, 3))
            draws *= (vision.noise_m, vision.noise_m, vision.heading_noise_rad)
            noise = draws.tolist()
        world = self._world(truth, noise)
        delay = round(vision.latency_ms * 1e6 / self.frame_ns)
        self._seen.append(world)
        while len(self._seen) > delay + 1:
            self._seen.popleft()
        return self._seen[0]

    def _frame_tick(self) -> None:
        self.frames_seen += 1
        truth = self._capture()
        world = self._seen_world(truth)
        t_ms = self.now_ns // 1_000_000
        self.seq = (self.seq + 1) % 0x10000
        if self.plan_fn is not None:
            if self.hold_s > 0.0:
                frame = halt_frame(seq=self.seq, t_ms=t_ms, world=world)
            else:
                plan = self.plan_fn(world)
                self.last_plan = plan
                self.name_keeper(plan)
                frame = frame_from_plan(plan, world, seq=self.seq, t_ms=t_ms)
            self.send_bytes(encode(frame))
        if self.chaser is not None:
            poses = [self.physics.opponent_pose(i) for i in range(len(self.physics.opponents))]
            home_xy = [(r.x_m, r.y_m) for r in world.home]
            ball = None if world.ball is None else (world.ball.x_m, world.ball.y_m)
            opp_frame = self.chaser.frame(poses, home_xy, ball, t_ms)
            if self.hold_s > 0.0:
                opp_frame = RadioFrame(
                    opp_frame.seq, opp_frame.t_ms, True, opp_frame.ball_mm, opp_frame.robots, ()
                )
            points = FramePoints.of(opp_frame, *self.opp_firmware[0].obstacle_radii_m)
            for fw in self.opp_firmware:
                fw.receive(opp_frame, self.now_ns, points)
        if self.hold_s <= 0.0:
            self._sample(truth)

    def name_keeper(self, plan: Plan) -> None:
        """The plan's live goalie is the keeper the referee lets into the goal area (a team may
        name a new one, as reallocation does when its goalie fails); only one robot at a time."""
        keeper = next(
            (
                r.id
                for r in plan.robots
                if r.role is Role.GOALIE
                and r.health is not RobotHealth.FAILED
                and 0 <= r.id < len(self.firmware)
                and r.id not in self.failed
            ),
            None,
        )
        if keeper is None or keeper == self.keeper:
            return
        self.firmware[self.keeper].designate_keeper(False)
        self.firmware[keeper].designate_keeper(True)
        self.keeper = keeper

    def send_bytes(self, data: bytes) -> None:
        """The host's radio: at once without a baud rate, else on the air in its frame time."""
        if self.config.radio.baud == 0:
            self.frames_sent += 1
            self.receive_bytes(data)
            return
        self._waiting = (self.now_ns, data)
        self._radio_tick()

    def _radio_tick(self) -> None:
        """Deliver the frame whose last byte has arrived; put the newest waiting one on air."""
        if self._in_flight is not None and self.now_ns >= self._in_flight[0]:
            data = self._in_flight[1]
            self._in_flight = None
            self.frames_sent += 1
            self.receive_bytes(data)
        if self._waiting is not None and self.now_ns >= self._air_free_ns:
            (made_ns, data), self._waiting = self._waiting, None
            # Back to back while frames wait: the air is free again at the previous last byte.
            start_ns = max(self._air_free_ns, made_ns)
            radio = self.config.radio
            self._air_free_ns = start_ns + wire_time_ns(radio.air_bytes or len(data), radio.baud)
            self._in_flight = (self._air_free_ns, data)

    def receive_bytes(self, data: bytes) -> None:
        """Radio bytes arriving at the robots (the simulator's end of the radio link)."""
        for frame in self.decoder.feed(data):
            points = FramePoints.of(frame, *self.firmware[0].obstacle_radii_m)
            for index, fw in enumerate(self.firmware):
                if index not in self.failed:
                    fw.receive(frame, self.now_ns, points)

    def _control_tick(self) -> None:
        physics = self.physics
        for index, fw in enumerate(self.firmware):
            if index in self.failed:
                physics.drive_home(index, 0.0, 0.0)
                continue
            wheels = fw.update(self.now_ns)
            physics.drive_home(index, wheels.left_mps, wheels.right_mps)
            if wheels.kick and physics.kick_home(index, wheels.kick_speed_mps):
                self._count_kick()
        for index, fw in enumerate(self.opp_firmware):
            wheels = fw.update(self.now_ns)
            physics.drive_opponent(index, wheels.left_mps, wheels.right_mps)
            if wheels.kick:
                physics.kick_opponent(index, wheels.kick_speed_mps)

    def _count_kick(self) -> None:
        """A kick that left the kicker: on goal if its line crosses the opponent goal mouth."""
        self.kicks += 1
        bx, by, vx, vy = self.physics.ball_state()
        half = self.field.half_length_m
        if vx > 0 and abs(by + vy * (half - bx) / vx) <= self.field.goal_width_m / 2.0:
            self.kicks_on_goal += 1

    def _sample(self, truth: _Truth) -> None:
        frame_s = self.frame_ns / 1e9
        self.metrics.sample(
            self.referee.clock_s,
            frame_s,
            [(h[0], h[1]) for h in truth.home],
            [fw.wants_motion and i not in self.failed for i, fw in enumerate(self.firmware)],
            [n > 0 for n in self.physics.contacts.touching],
            (truth.ball[0], truth.ball[1]),
            [(o[0], o[1]) for o in truth.others],
        )


def _goalie_config(config: FirmwareConfig) -> FirmwareConfig:
    return replace(config, may_enter_goal_area=True)


def _mirrored(config: FirmwareConfig) -> FirmwareConfig:
    return replace(config, home_goal_sign=-config.home_goal_sign)

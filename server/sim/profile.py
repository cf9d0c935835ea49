"""Robot profiles: the physical quantities of the robots, their vision and their radio.

``modern`` is the simulator's robots as they were before profiles existed (a 1.8 m/s kicker,
8 cm avoidance circles, vision at 25 fps with the plan on the robots at once). ``rr98`` is the
paper's RoboRoos '98 as far as the paper lets us know them (docs/simulator.md gives every number
beside the paper's words). A profile is one frozen dataclass of physical quantities, so a
sensitivity analysis can vary one at a time with ``dataclasses.replace``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from server.radio.link import wire_time_ns
from server.sim.dig import DigConfig
from server.sim.engine import MatchConfig, RadioConfig, VisionConfig
from server.sim.physics import PhysicsConfig

TYPICAL_FRAME_BYTES = 98
"""A radio frame v1 for five robots with five opponents (measured with ``encode``)."""


RR98_PACKET_BYTES = 38
"""The longest packet 9600 bps 8N1 carries in one 25 fps frame time (9600 / 10 / 25 = 38.4)."""


@dataclass(frozen=True, slots=True)
class RobotProfile:
    name: str
    kicker: bool
    """False: no kicker; a kick is the drive through the ball (paper §3.3)."""
    kick_speed_mps: float
    """The kicker's ball speed (ignored without a kicker)."""
    drive_through_mps: float
    """The speed of the charge through the ball once on the line behind it."""
    max_speed_mps: float
    max_accel_mps2: float
    teammate_gap_m: float
    """The face-to-face gap the navigation keeps to a team-mate."""
    opponent_gap_m: float
    """The face-to-face gap the navigation keeps to an opponent or a block."""
    vision_fps: float
    vision_latency_ms: float
    vision_noise_m: float
    vision_heading_noise_rad: float
    radio_baud: int
    """0: the plan reaches the robots the moment it is made; else 8N1 serial at this rate."""
    radio_packet_bytes: int = 0
    """0: a plan is on the air for its frame v1's length; else for a packet this long (the
    paper's packet length is not given; docs/simulator.md)."""
    ball_rolling_decel_mps2: float = 0.4
    """The carpet's rolling resistance on the ball (the field is not described in the paper)."""
    corner_panel_m: float = 0.0
    """The field's corner panels (legs, m; 0: square corners)."""
    drive_through_others: bool = False
    """Without a kicker: whether the plain drive at a ball left still runs straight through
    team-mates' clearances (True) or keeps to the navigation (``server.sim.dig``)."""

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            if item.name in ("name", "kicker", "drive_through_others"):
                continue
            if item.name in ("radio_baud", "radio_packet_bytes") and not (
                type(value) is int and value >= 0
            ):
                raise ValueError(f"profile {item.name} must be an integer >= 0, got {value!r}")
            if isinstance(value, bool) or not (
                isinstance(value, int | float) and math.isfinite(value) and value >= 0
            ):
                raise ValueError(f"profile {item.name} must be a finite number >= 0, got {value!r}")
        for name in ("kick_speed_mps", "drive_through_mps", "max_speed_mps", "max_accel_mps2"):
            if getattr(self, name) <= 0:
                raise ValueError(f"profile {name} must be positive, got {getattr(self, name)}")
        if not 1.0 <= self.vision_fps <= 100.0:
            raise ValueError(f"profile vision_fps must be in [1, 100], got {self.vision_fps}")

    def pose_delay_ns(self) -> int:
        """The age of a frame's poses as the firmware reckons it: vision's latency and one
        typical frame's air time; 0 (no bridging) with an instant radio."""
        if self.radio_baud == 0:
            return 0
        return round(self.vision_latency_ms * 1e6) + wire_time_ns(
            self.radio_packet_bytes or TYPICAL_FRAME_BYTES, self.radio_baud
        )

    def match_config(self, opponents: str = "stationary") -> MatchConfig:
        """The match these robots play: physics, firmware, vision and radio."""
        base = MatchConfig()
        # Other robots count as circles whose edge is the gap beyond a robot's half width.
        half_width_m = 0.5 * base.physics.robot_size_m
        firmware = replace(
            base.firmware,
            kicker=self.kicker,
            dig=None if self.kicker else DigConfig(through_others=self.drive_through_others),
            # Progress for stall detection about eight standard deviations of vision's noise
            # (modern's 2 cm and 0.25 rad are the very values it had before profiles).
            stall_move_m=max(0.02, round(8.0 * self.vision_noise_m, 6)),
            stall_turn_rad=max(0.25, round(8.0 * self.vision_heading_noise_rad, 6)),
            charge_speed_mps=self.drive_through_mps,
            max_speed_mps=self.max_speed_mps,
            max_accel_mps2=self.max_accel_mps2,
            pose_delay_ns=self.pose_delay_ns(),
            # Rounded so that modern's 0.08 m is the very float it was before profiles.
            teammate_radius_m=round(
                2.0 * half_width_m + self.teammate_gap_m - base.firmware.avoid_radius_m, 9
            ),
            opponent_radius_m=round(
                2.0 * half_width_m + self.opponent_gap_m - base.firmware.avoid_radius_m, 9
            ),
        )
        physics: PhysicsConfig = replace(
            base.physics,
            kick_speed_mps=self.kick_speed_mps,
            rolling_decel_mps2=self.ball_rolling_decel_mps2,
            corner_panel_m=self.corner_panel_m,
        )
        vision = VisionConfig(
            noise_m=self.vision_noise_m,
            heading_noise_rad=self.vision_heading_noise_rad,
            latency_ms=self.vision_latency_ms,
            fps=self.vision_fps,
        )
        return replace(
            base,
            opponents=opponents,
            physics=physics,
            firmware=firmware,
            vision=vision,
            radio=RadioConfig(baud=self.radio_baud, air_bytes=self.radio_packet_bytes),
        )


MODERN = RobotProfile(
    name="modern",
    kicker=True,
    kick_speed_mps=1.8,
    drive_through_mps=0.7,
    max_speed_mps=1.0,
    max_accel_mps2=1.5,
    teammate_gap_m=0.01,
    opponent_gap_m=0.01,
    vision_fps=25.0,
    vision_latency_ms=40.0,
    vision_noise_m=0.002,
    vision_heading_noise_rad=0.02,
    radio_baud=0,
)
"""Today's robots: 8 cm circles (a gap of 1 cm between 0.15 m squares face to face)."""

RR98 = RobotProfile(
    name="rr98",
    kicker=False,
    kick_speed_mps=1.8,
    drive_through_mps=1.0,
    max_speed_mps=1.0,
    max_accel_mps2=1.5,
    teammate_gap_m=0.15,
    opponent_gap_m=0.01,
    vision_fps=25.0,
    vision_latency_ms=80.0,
    vision_noise_m=0.005,
    vision_heading_noise_rad=0.05,
    radio_baud=9600,
    # The paper gives 9600 bps and, after the competition, 25 fps vision with a plan each frame:
    # a packet sent every 40 ms at 9600 bps 8N1 holds at most 38 bytes (docs/simulator.md).
    radio_packet_bytes=RR98_PACKET_BYTES,
    corner_panel_m=0.03,
)
"""The paper's robots; each number's source is in docs/simulator.md ("Robot profiles")."""

RR98_COMPETITION = replace(RR98, name="rr98", vision_fps=6.0)
"""RR98 with the 4-8 fps vision of the RoboCup '98 competition (``--vision-fps 6``)."""

PROFILES: dict[str, RobotProfile] = {"modern": MODERN, "rr98": RR98}
PROFILE_NAMES: tuple[str, ...] = tuple(PROFILES)

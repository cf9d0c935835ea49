"""Tracking: sightings over time to a WorldState with kept identities, velocities and ages.

Paper section 2.3: home robots look identical, so each keeps its id by matching sightings to
the closest last known location, here predicted forward at constant velocity by a Kalman filter
(one per object, white-noise acceleration). A sighting implying an impossible speed from the
object's last seen position is rejected; objects unseen for longer than ``keep_*_ns`` leave the
world (home robots are re-acquired by their last known location); duplicate and out-of-order
frames are ignored, and a jump in time resets the tracks. Sightings that carry an id (league
vision reads the robots' patterns) keep that id instead: they match their own track, never a
neighbour's, and a new id starts a new track (its role comes later, from ``set_roles``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum

from server.field import DEFAULT_FIELD, FieldSpec
from server.vision.identify import Detections, Sighting
from server.world import Ball, HomeRobot, Opponent, Role, WorldState

MAX_HOME = 5


@dataclass(frozen=True, slots=True)
class TrackerParams:
    keep_robot_ns: int = 1_000_000_000
    keep_ball_ns: int = 1_000_000_000
    max_robot_speed_mps: float = 3.0
    max_ball_speed_mps: float = 12.0
    gate_margin_m: float = 0.04
    """Slack on the speed test for measurement noise."""
    robot_accel_mps2: float = 6.0
    ball_accel_mps2: float = 40.0
    """Process noise: the standard deviation of unmodelled acceleration (kicks, bounces)."""
    measurement_sigma_m: float = 0.004
    confirm_hits: int = 2
    """Sightings before a new opponent or ball track is kept while unseen: one-frame clutter
    is reported only in its own frame, and never beats a confirmed ball."""
    max_extrapolate_ns: int = 100_000_000
    """An unseen object is predicted forward this far at most, then held where it was."""
    time_jump_ns: int = 3_000_000_000
    max_opponent_tracks: int = 12

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
                raise ValueError(f"tracker.{name} must be a positive number, got {value!r}")


class FrameStatus(StrEnum):
    TRACKED = "tracked"
    COASTED = "coasted"
    """No sightings this frame (a bad frame): the tracks only aged."""
    IGNORED = "ignored"
    """A duplicate or out-of-order frame."""
    RESET = "reset"
    """Time jumped: the tracks were reset, then the frame was tracked."""


class _Track:
    """One object's Kalman filter. Both axes share one covariance (same noise, same times)."""

    __slots__ = (
        "hits", "id", "lx", "ly", "pp", "pv", "role", "seen_ns", "t_ns", "theta", "vv", "vx",
        "vy", "x", "y",
    )  # fmt: skip

    def __init__(self, s: Sighting, t_ns: int, track_id: int = -1, role: Role | None = None):
        self.id, self.role = track_id, role
        self.x, self.y, self.vx, self.vy = s.x_m, s.y_m, 0.0, 0.0
        self.theta = 0.0 if math.isnan(s.theta_rad) else s.theta_rad
        self.lx, self.ly = s.x_m, s.y_m  # where it was last seen
        self.pp, self.pv, self.vv = 1e-4, 0.0, 4.0
        self.t_ns = self.seen_ns = t_ns
        self.hits = 1

    def predict(self, t_ns: int, accel: float, max_extrapolate_ns: int) -> None:
        target = min(t_ns, self.seen_ns + max_extrapolate_ns)
        if target <= self.t_ns:
            return
        dt = (target - self.t_ns) * 1e-9
        q = accel * accel
        self.x += self.vx * dt
        self.y += self.vy * dt
        self.pp += dt * (2.0 * self.pv + dt * self.vv) + q * dt**4 / 4.0
        self.pv += dt * self.vv + q * dt**3 / 2.0
        self.vv += q * dt * dt
        self.t_ns = target

    def correct(self, s: Sighting, t_ns: int, sigma_m: float) -> None:
        gain_p = self.pp / (self.pp + sigma_m * sigma_m)
        gain_v = self.pv / (self.pp + sigma_m * sigma_m)
        ex, ey = s.x_m - self.x, s.y_m - self.y
        self.x += gain_p * ex
        self.y += gain_p * ey
        self.vx += gain_v * ex
        self.vy += gain_v * ey
        self.vv -= gain_v * self.pv
        self.pv *= 1.0 - gain_p
        self.pp *= 1.0 - gain_p
        if not math.isnan(s.theta_rad):
            self.theta = s.theta_rad
        self.lx, self.ly = s.x_m, s.y_m
        self.t_ns = self.seen_ns = t_ns
        self.hits += 1

    def reachable(self, s: Sighting, t_ns: int, max_speed: float, margin: float) -> bool:
        dt = (t_ns - self.seen_ns) * 1e-9
        return math.hypot(s.x_m - self.lx, s.y_m - self.ly) <= max_speed * dt + margin


def _associate(
    tracks: Sequence[_Track],
    sightings: Sequence[Sighting],
    t_ns: int,
    max_speed: float,
    margin: float,
) -> tuple[list[tuple[_Track, Sighting]], list[Sighting]]:
    """Greedy nearest-prediction matching (closest pairs first) among reachable pairs."""
    pairs = []
    for i, track in enumerate(tracks):
        for j, s in enumerate(sightings):
            if track.reachable(s, t_ns, max_speed, margin):
                pairs.append((math.hypot(s.x_m - track.x, s.y_m - track.y), i, j))
    pairs.sort()
    used_t: set[int] = set()
    used_s: set[int] = set()
    matched = []
    for _, i, j in pairs:
        if i not in used_t and j not in used_s:
            used_t.add(i)
            used_s.add(j)
            matched.append((tracks[i], sightings[j]))
    return matched, [s for j, s in enumerate(sightings) if j not in used_s]


class Tracker:
    """Keeps the tracked world between frames; one instance per camera stream."""

    def __init__(
        self,
        initial: WorldState | None = None,
        *,
        field: FieldSpec = DEFAULT_FIELD,
        params: TrackerParams | None = None,
    ) -> None:
        self.params = TrackerParams() if params is None else params
        self.field = initial.field if initial is not None else field
        self._home: list[_Track] = []
        self._assigned = initial is not None
        if initial is not None:
            for robot in initial.home:
                start = Sighting(robot.x_m, robot.y_m, math.nan, math.nan, robot.theta_rad)
                track = _Track(start, -(1 << 62), robot.id, robot.role)
                track.hits = 0  # a start pose, not a sighting: reported once seen
                self._home.append(track)
        self._opponents: list[_Track] = []
        self._balls: list[_Track] = []
        self.t_ns: int | None = None

    def reset(self) -> None:
        """Forget motion and clutter; home robots keep only their last known location."""
        for track in self._home:
            track.vx = track.vy = 0.0
            track.pp, track.pv, track.vv = 1e-4, 0.0, 4.0
            track.seen_ns = track.t_ns = -(1 << 62)
        self._opponents.clear()
        self._balls.clear()

    def update(self, t_ns: int, detections: Detections | None) -> FrameStatus:
        """Advance to ``t_ns`` with this frame's sightings (None: a frame that showed nothing)."""
        p = self.params
        status = FrameStatus.TRACKED if detections is not None else FrameStatus.COASTED
        if self.t_ns is not None:
            if t_ns <= self.t_ns and self.t_ns - t_ns <= p.time_jump_ns:
                return FrameStatus.IGNORED
            if abs(t_ns - self.t_ns) > p.time_jump_ns:
                self.reset()
                status = FrameStatus.RESET
        self.t_ns = t_ns
        for track in (*self._home, *self._opponents):
            track.predict(t_ns, p.robot_accel_mps2, p.max_extrapolate_ns)
        for track in self._balls:
            track.predict(t_ns, p.ball_accel_mps2, p.max_extrapolate_ns)
        if detections is not None:
            self._update_home(t_ns, detections.home)
            self._update_others(self._opponents, t_ns, detections.opponents, p.max_robot_speed_mps)
            self._update_others(self._balls, t_ns, detections.balls, p.max_ball_speed_mps)
        self._opponents = self._fresh(self._opponents, t_ns, p.keep_robot_ns)
        self._balls = self._fresh(self._balls, t_ns, p.keep_ball_ns)
        if len(self._opponents) > p.max_opponent_tracks:  # keep the most recently seen
            self._opponents.sort(key=lambda k: k.seen_ns, reverse=True)
            del self._opponents[p.max_opponent_tracks :]
        return status

    def _live(self, track: _Track, t_ns: int, keep_ns: int) -> bool:
        return track.hits > 0 and t_ns - track.seen_ns <= keep_ns

    def _fresh(self, tracks: list[_Track], t_ns: int, keep_ns: int) -> list[_Track]:
        confirm = self.params.confirm_hits
        return [
            k
            for k in tracks
            if t_ns - k.seen_ns <= keep_ns and (k.hits >= confirm or k.seen_ns == t_ns)
        ]

    def _update_home(self, t_ns: int, sightings: Sequence[Sighting]) -> None:
        if any(s.robot_id >= 0 for s in sightings):
            self._update_home_by_id(t_ns, sightings)
            return
        p = self.params
        live = [t for t in self._home if self._live(t, t_ns, p.keep_robot_ns)]
        matched, rest = _associate(live, sightings, t_ns, p.max_robot_speed_mps, p.gate_margin_m)
        for track, s in matched:
            track.correct(s, t_ns, p.measurement_sigma_m)
        if not self._assigned and rest:
            self._first_assignment(t_ns, rest)
            return
        # Lost robots are re-acquired by their last known location (no speed test: they may
        # have been carried anywhere while unseen).
        lost = [t for t in self._home if not self._live(t, t_ns, p.keep_robot_ns)]
        pairs = sorted(
            (math.hypot(s.x_m - t.lx, s.y_m - t.ly), i, j)
            for i, t in enumerate(lost)
            for j, s in enumerate(rest)
        )
        used_t: set[int] = set()
        used_s: set[int] = set()
        for _, i, j in pairs:
            if i not in used_t and j not in used_s:
                used_t.add(i)
                used_s.add(j)
                track, s = lost[i], rest[j]
                fresh = _Track(s, t_ns, track.id, track.role)
                if math.isnan(s.theta_rad):
                    fresh.theta = track.theta
                self._home[self._home.index(track)] = fresh

    def _update_home_by_id(self, t_ns: int, sightings: Sequence[Sighting]) -> None:
        """The source names each robot: one track per id, re-acquired wherever it reappears."""
        self._assigned = True
        p = self.params
        by_id = {track.id: track for track in self._home}
        for s in sightings:
            if s.robot_id < 0:
                continue
            track = by_id.get(s.robot_id)
            if track is not None and self._live(track, t_ns, p.keep_robot_ns):
                track.correct(s, t_ns, p.measurement_sigma_m)
                continue
            role = Role.CENTRE if track is None or track.role is None else track.role
            fresh = _Track(s, t_ns, s.robot_id, role)
            if track is None:
                self._home.append(fresh)
            else:
                self._home[self._home.index(track)] = fresh
            by_id[s.robot_id] = fresh

    def set_roles(self, roles: dict[int, Role]) -> None:
        """Give tracked robots new roles (a referee's goalkeeper, a team that grew)."""
        for track in self._home:
            if track.id in roles:
                track.role = roles[track.id]

    def _first_assignment(self, t_ns: int, sightings: Sequence[Sighting]) -> None:
        """Without a start file: ids by x from the home goal, roles in the order of Role."""
        self._assigned = True
        roles = list(Role)
        for s in sorted(sightings, key=lambda s: s.x_m)[:MAX_HOME]:
            n = len(self._home)
            self._home.append(_Track(s, t_ns, n, roles[n]))

    def _update_others(
        self, tracks: list[_Track], t_ns: int, sightings: Sequence[Sighting], max_speed: float
    ) -> None:
        p = self.params
        matched, rest = _associate(tracks, sightings, t_ns, max_speed, p.gate_margin_m)
        for track, s in matched:
            track.correct(s, t_ns, p.measurement_sigma_m)
        tracks.extend(_Track(s, t_ns) for s in rest)

    # --- output -----------------------------------------------------------------------------

    def home_ages_ns(self) -> dict[int, int | None]:
        """Each home id's age (None: lost or not yet seen)."""
        t = self.t_ns if self.t_ns is not None else 0
        keep = self.params.keep_robot_ns
        return {k.id: (t - k.seen_ns if self._live(k, t, keep) else None) for k in self._home}

    def world(self) -> WorldState:
        p = self.params
        t = self.t_ns if self.t_ns is not None else 0
        home = tuple(
            HomeRobot(k.id, k.x, k.y, k.theta, k.role or Role.CENTRE, k.vx, k.vy, t - k.seen_ns)
            for k in sorted(self._home, key=lambda k: k.id)
            if self._live(k, t, p.keep_robot_ns)
        )
        opponents = tuple(Opponent(k.x, k.y, k.vx, k.vy, t - k.seen_ns) for k in self._opponents)
        ball = None
        if self._balls:
            k = max(self._balls, key=lambda k: (k.hits >= p.confirm_hits, k.seen_ns, k.hits))
            ball = Ball(k.x, k.y, k.vx, k.vy, t - k.seen_ns)
        return WorldState(ball, home, opponents, self.field, t)

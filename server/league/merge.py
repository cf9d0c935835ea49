"""Several cameras to one view of the field, duplicates in the overlaps joined.

League vision sends one packet per camera, each camera on its own clock tick, and neighbouring
cameras overlap, so one robot may come in from two cameras at once. The merger keeps each
camera's newest frame; ``take`` joins the frames of the last ``window_ns`` into one: a robot id
seen by two cameras is one robot (confidence-weighted mean of the positions, circular mean of the
headings), and id-less robots and balls closer than ``join_m`` are one object. The tracker then
filters the merged view over time.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from server.league.decode import CameraFrame, Seen
from server.league.view import LeagueView, TeamColour
from server.vision.identify import Detections, Sighting

WINDOW_NS = 40_000_000
"""Frames at most this much older than the newest are merged (cameras run at 60-75 Hz)."""
ROBOT_JOIN_M = 0.09
BALL_JOIN_M = 0.10
MIN_CONFIDENCE = 0.1


@dataclass(frozen=True, slots=True)
class MergedFrame:
    t_ns: int
    """Local time of the newest camera frame merged."""
    cameras: int
    balls: tuple[Seen, ...]
    """Best (most confident) first."""
    yellow: tuple[Seen, ...]
    blue: tuple[Seen, ...]


def _mean(group: Sequence[Seen]) -> Seen:
    if len(group) == 1:
        return group[0]
    weights = [max(s.confidence, 1e-6) for s in group]
    total = sum(weights)
    x = sum(w * s.x_m for w, s in zip(weights, group, strict=True)) / total
    y = sum(w * s.y_m for w, s in zip(weights, group, strict=True)) / total
    headed = [(w, s.theta_rad) for w, s in zip(weights, group, strict=True)]
    headed = [(w, t) for w, t in headed if not math.isnan(t)]
    theta = math.nan
    if headed:
        theta = math.atan2(
            sum(w * math.sin(t) for w, t in headed), sum(w * math.cos(t) for w, t in headed)
        )
    best = max(group, key=lambda s: s.confidence)
    return Seen(x, y, theta, best.robot_id, max(s.confidence for s in group), best.u_px, best.v_px)


def _clusters(seen: Iterable[Seen], join_m: float) -> list[list[Seen]]:
    groups: list[list[Seen]] = []
    for s in seen:
        for group in groups:
            if math.hypot(group[0].x_m - s.x_m, group[0].y_m - s.y_m) <= join_m:
                group.append(s)
                break
        else:
            groups.append([s])
    return groups


def join_robots(seen: Iterable[Seen], join_m: float = ROBOT_JOIN_M) -> tuple[Seen, ...]:
    """One entry per robot: by id where there is one (the nearest sightings of an id within
    ``join_m`` of its most confident one; a far one is a misread pattern and left out), by
    distance otherwise."""
    by_id: dict[int, list[Seen]] = {}
    anonymous: list[Seen] = []
    for s in seen:
        if s.robot_id < 0:
            anonymous.append(s)
        elif (group := by_id.get(s.robot_id)) is None:
            by_id[s.robot_id] = [s]
        else:
            group.append(s)
    out = []
    for robot_id in sorted(by_id):
        group = by_id[robot_id]
        if len(group) == 1:  # seen by one camera: nothing to join
            out.append(group[0])
            continue
        best = max(group, key=_confidence)
        near = [s for s in group if math.hypot(s.x_m - best.x_m, s.y_m - best.y_m) <= join_m]
        out.append(_mean(near))
    out.extend(_mean(group) for group in _clusters(anonymous, join_m))
    return tuple(out)


def _confidence(s: Seen) -> float:
    return s.confidence


def join_balls(seen: Iterable[Seen], join_m: float = BALL_JOIN_M) -> tuple[Seen, ...]:
    merged = [_mean(group) for group in _clusters(seen, join_m)]
    return tuple(sorted(merged, key=lambda s: -s.confidence))


class CameraMerger:
    """The newest frame of each camera, joined into one view on ``take``."""

    def __init__(
        self,
        *,
        window_ns: int = WINDOW_NS,
        min_confidence: float = MIN_CONFIDENCE,
    ) -> None:
        self.window_ns = window_ns
        self.min_confidence = min_confidence
        self._latest: dict[int, tuple[int, CameraFrame]] = {}
        self._new = False

    def add(self, frame: CameraFrame, t_ns: int) -> None:
        """A camera's frame captured at local time ``t_ns``; an older one than that camera's
        newest (a reordered datagram) is ignored."""
        held = self._latest.get(frame.camera_id)
        if held is not None and t_ns <= held[0]:
            return
        self._latest[frame.camera_id] = (t_ns, frame)
        self._new = True

    def take(self) -> MergedFrame | None:
        """The merged view, or None when no camera sent anything since the last ``take``."""
        if not self._new:
            return None
        self._new = False
        newest = max(t for t, _ in self._latest.values())
        frames = [f for t, f in self._latest.values() if t >= newest - self.window_ns]

        def confident(items: Iterable[Seen]) -> list[Seen]:
            return [s for s in items if s.confidence >= self.min_confidence]

        return MergedFrame(
            newest,
            len(frames),
            join_balls(confident(b for f in frames for b in f.balls)),
            join_robots(confident(r for f in frames for r in f.yellow)),
            join_robots(confident(r for f in frames for r in f.blue)),
        )

    def forget(self) -> None:
        self._latest.clear()
        self._new = False


def _sighting(s: Seen, view: LeagueView, robot_id: int = -1) -> Sighting:
    x_m, y_m = view.to_ours(s.x_m, s.y_m)
    theta = math.nan if math.isnan(s.theta_rad) else view.angle_to_ours(s.theta_rad)
    return Sighting(x_m, y_m, s.u_px, s.v_px, theta, s.confidence, robot_id)


def detections(merged: MergedFrame, view: LeagueView) -> Detections:
    """The merged view in our frame: our colour's robots are home (with their ids; one without
    an id cannot be told from its team-mates and is left out), the other colour's are
    opponents."""
    ours, theirs = (
        (merged.yellow, merged.blue)
        if view.colour is TeamColour.YELLOW
        else (merged.blue, merged.yellow)
    )
    return Detections(
        balls=tuple(_sighting(s, view) for s in merged.balls),
        home=tuple(_sighting(s, view, s.robot_id) for s in ours if s.robot_id >= 0),
        opponents=tuple(_sighting(s, view) for s in theirs),
    )

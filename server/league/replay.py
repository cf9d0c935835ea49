"""SSL logs as frames by time, the shape the replay view reads recordings in, and recordings
exported as SSL logs.

``LogReplay.frame_at(t_ns)`` is the world at log time ``t_ns`` with no pass over the log before
it: the vision records of the last ``WARMUP_NS`` go through a fresh ``LeagueVision`` (with the
newest geometry before them) and the newest referee message gives the gate and the sides. Each
look-up touches a few hundred records found by the index, so seeking anywhere costs the same.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import numpy as np
import numpy.typing as npt
from mcap.reader import McapReader, make_reader

from server.console.ticks import LoopEvent
from server.field import FieldSpec
from server.league.encode import detection_packet, geometry_packet
from server.league.log import MessageType, SslLog, SslLogWriter
from server.league.referee import RefereeState, changes, referee_state
from server.league.view import LeagueView, TeamColour
from server.league.vision import LeagueVision
from server.league.wire import PacketError, parse_referee
from server.recording import records, topics
from server.snapshot import SnapshotError
from server.world import WorldState

WARMUP_NS = 150_000_000
"""Vision replayed before the asked time, for the tracker to settle (velocities, merging)."""
STEP_NS = 10_000_000
"""While warming up, cameras are merged and tracked at most this often (a loop tick would)."""


@dataclass(frozen=True, slots=True)
class LogFrame:
    t_ns: int
    world: WorldState
    referee: RefereeState | None


class LogReplay:
    """One team's view of an SSL log, by time."""

    def __init__(self, log: SslLog, colour: TeamColour = TeamColour.YELLOW) -> None:
        self.log, self.colour = log, colour
        self._vision = log.positions_of((MessageType.SSL_VISION_2014,))
        self._referee = log.positions_of((MessageType.SSL_REFBOX_2013,))
        self._vision_ns = log.times_ns[self._vision]

    @property
    def start_ns(self) -> int | None:
        return self.log.start_ns

    @property
    def end_ns(self) -> int | None:
        return self.log.end_ns

    def frame_times_ns(self) -> npt.NDArray[np.int64]:
        """The log time of every vision record (one per camera frame)."""
        return self._vision_ns

    def _last_before(self, positions: npt.NDArray[np.int64], at: int) -> int:
        k = int(np.searchsorted(positions, at, side="right")) - 1
        return int(positions[k]) if k >= 0 else -1

    def referee_at(self, t_ns: int) -> RefereeState | None:
        at = self.log.index_at(t_ns)
        k = int(np.searchsorted(self._referee, at, side="right")) - 1
        while k >= 0:  # the newest referee message that decodes
            try:
                return referee_state(
                    parse_referee(self.log.record(int(self._referee[k])).payload), self.colour
                )
            except PacketError:
                k -= 1
        return None

    def frame_at(self, t_ns: int) -> LogFrame:
        referee = self.referee_at(t_ns)
        vision = LeagueVision(self.colour)
        if referee is not None:
            vision.set_side(referee.blue_on_positive_half)
            vision.set_goalie(referee.our_goalie)
        at = self.log.index_at(t_ns)
        first = self.log.index_after(t_ns - WARMUP_NS)
        geometry = self._last_before(self.log.geometry_records, first - 1)
        if geometry >= 0:
            vision.feed(self.log.record(geometry).payload, self.log.record(geometry).t_ns)
        lo = int(np.searchsorted(self._vision, first, side="left"))
        hi = int(np.searchsorted(self._vision, at, side="right"))
        stepped_ns: int | None = None
        for k in range(lo, hi):
            record = self.log.record(int(self._vision[k]))
            vision.feed(record.payload, record.t_ns)
            if stepped_ns is None or record.t_ns - stepped_ns >= STEP_NS or k == hi - 1:
                vision.step()
                stepped_ns = record.t_ns
        return LogFrame(t_ns, vision.world(), referee)

    def frame_after(self, t_ns: int) -> LogFrame | None:
        """The frame of the first vision record strictly after ``t_ns`` (a step forward)."""
        k = int(np.searchsorted(self._vision_ns, t_ns, side="right"))
        return self.frame_at(int(self._vision_ns[k])) if k < len(self._vision_ns) else None

    def frame_before(self, t_ns: int) -> LogFrame | None:
        """The frame of the last vision record strictly before ``t_ns`` (a step back)."""
        k = int(np.searchsorted(self._vision_ns, t_ns, side="left")) - 1
        return self.frame_at(int(self._vision_ns[k])) if k >= 0 else None

    def events(self) -> list[LoopEvent]:
        """The referee's changes as the loop's events (kind ``referee``), for the timeline."""
        return [LoopEvent(t_ns, kind, detail) for t_ns, kind, detail in self.referee_events()]

    def close(self) -> None:
        self.log.close()

    def referee_events(self) -> Iterator[tuple[int, str, str]]:
        """(t_ns, kind, detail) for every referee change in the log, in order."""
        old: RefereeState | None = None
        for position in self._referee:
            record = self.log.record(int(position))
            try:
                new = referee_state(parse_referee(record.payload), self.colour)
            except PacketError:
                continue
            for kind, detail in changes(old, new):
                yield record.t_ns, kind, detail
            old = new


def export_recording(
    recording: Path, out: Path, colour: TeamColour = TeamColour.YELLOW
) -> tuple[int, int]:
    """A recording's ``/world`` frames as an SSL log of vision packets (geometry first and
    whenever the field changes); (frames written, frames skipped as unreadable).

    Receive times are unix nanoseconds, as league logs have them, from the wall-clock start
    the recording's metadata keeps; without it, the recording's own log times."""
    view = LeagueView(colour)
    written = skipped = 0
    field: FieldSpec | None = None
    with recording.open("rb") as stream, SslLogWriter(out) as writer:
        reader = make_reader(stream)
        to_unix_ns = _unix_offset_ns(reader)
        for _, _, message in reader.iter_messages(topics=[topics.WORLD]):
            try:
                world = records.world_from_body(json.loads(message.data)["world"])
            except (ValueError, KeyError, SnapshotError, TypeError):
                skipped += 1
                continue
            t_ns = message.log_time + to_unix_ns
            if world.field != field:
                field = world.field
                writer.write(t_ns, MessageType.SSL_VISION_2014, geometry_packet(field))
            packet = detection_packet(
                world, view, frame_number=written, t_capture_s=t_ns / 1e9, t_sent_s=t_ns / 1e9
            )
            writer.write(t_ns, MessageType.SSL_VISION_2014, packet)
            written += 1
    return written, skipped


def _unix_offset_ns(reader: McapReader) -> int:
    """unix time - log time, from the recorder's "match" metadata (0 when it has none)."""
    try:
        for metadata in reader.iter_metadata():
            if metadata.name == "match":
                started = datetime.fromisoformat(metadata.metadata["started_utc"])
                wall_ns = round(started.timestamp() * 1e9)
                return wall_ns - int(metadata.metadata["started_monotonic_ns"])
    except (KeyError, ValueError):
        pass
    return 0

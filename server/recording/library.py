"""The recordings a console serves: names checked against the one folder (a name never reaches
outside it), summaries and open readers cached by file size and time, bookmarks beside each file.

A name is a plain file name (``match-....mcap``); anything with a path in it, a dot-dot, or a
name of another kind is refused before the file system is asked. Bookmarks of a finished file go
to ``<name>.bookmarks.jsonl`` next to it (a finished MCAP is not appended to); the recording
being written takes them in its own ``/events``.
"""

from __future__ import annotations

import re
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import orjson

from server.console.ticks import LoopEvent
from server.recording import catalogue
from server.recording.catalogue import RecordingError, RecordingInfo
from server.recording.reader import RecordingReader
from server.recording.whatif_pool import WhatIfPool, default_workers
from server.recording.writer import PART_SUFFIX, Recorder

NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,200}\.mcap(\.part)?$")
BOOKMARKS_SUFFIX = ".bookmarks.jsonl"
LABEL_MAX = 120


class NoSuchRecordingError(LookupError):
    """No recording of that name here (or a name that cannot be one)."""


@dataclass(frozen=True, slots=True)
class Entry:
    info: RecordingInfo
    current: bool
    goals_for: int
    goals_against: int
    events: int


class Library:
    def __init__(
        self,
        directory: Path | None,
        *,
        only: str | None = None,
        current: Callable[[], Recorder | None] = lambda: None,
        whatif_workers: int | None = None,
    ) -> None:
        self.directory = None if directory is None else directory.resolve()
        self.only = only
        """Serve this one file of the folder (``maps-console replay FILE.mcap``)."""
        self.current = current
        self._lock = threading.Lock()
        self._infos: dict[Path, tuple[tuple[int, int], Entry]] = {}
        self._readers: dict[Path, tuple[tuple[int, int], RecordingReader]] = {}
        workers = default_workers(live=False) if whatif_workers is None else whatif_workers
        self.whatif = WhatIfPool(workers)
        """What-if over long ranges, in worker processes started on the first one."""

    # --- names -------------------------------------------------------------------------------

    def resolve(self, name: str) -> Path:
        """The file ``name`` names in the folder; NoSuchRecordingError for anything else."""
        if self.directory is None or not NAME.match(name) or ".." in name:
            raise NoSuchRecordingError(f"no recording named {name[:80]!r}")
        if self.only is not None and name != self.only:
            raise NoSuchRecordingError(f"no recording named {name!r}")
        path = self.directory / name
        if path.parent != self.directory or not path.is_file():
            raise NoSuchRecordingError(f"no recording named {name!r}")
        return path

    def names(self) -> list[str]:
        if self.directory is None or not self.directory.is_dir():
            return []
        paths = [*self.directory.glob("*.mcap"), *self.directory.glob(f"*.mcap{PART_SUFFIX}")]
        names = sorted(p.name for p in paths if p.is_file() and NAME.match(p.name))
        return [n for n in names if self.only is None or n == self.only]

    # --- summaries and readers --------------------------------------------------------------

    @staticmethod
    def _stamp(path: Path) -> tuple[int, int]:
        stat = path.stat()
        return stat.st_size, stat.st_mtime_ns

    def entries(self) -> list[Entry]:
        out = []
        for name in self.names():
            try:
                out.append(self.entry(self.resolve(name)))
            except (NoSuchRecordingError, OSError):
                continue  # removed while listing
        return out

    def entry(self, path: Path) -> Entry:
        stamp = self._stamp(path)
        with self._lock:
            cached = self._infos.get(path)
        if cached is not None and cached[0] == stamp:
            return cached[1]
        recorder = self.current()
        current = recorder is not None and path in (recorder.path, recorder.part_path)
        if current and recorder is not None and path == recorder.part_path:
            # Being written: reading it would scan a growing file on every listing.
            info = RecordingInfo(path, False, stamp[0], recorder.written, {}, None, None, {})
            kinds = [e.kind for e in recorder.events]
            return Entry(
                info, True, kinds.count("goal_for"), kinds.count("goal_against"), len(kinds)
            )
        try:
            info = catalogue.info(path)
        except RecordingError as error:
            info = RecordingInfo(path, False, stamp[0], 0, {}, None, None, {}, str(error))
        events = self._events_for_summary(path, info)
        goals_for = sum(1 for e in events if e.kind == "goal_for")
        goals_against = sum(1 for e in events if e.kind == "goal_against")
        entry = Entry(info, current, goals_for, goals_against, len(events))
        with self._lock:
            self._infos[path] = (stamp, entry)
        return entry

    def _events_for_summary(self, path: Path, info: RecordingInfo) -> list[LoopEvent]:
        if not info.finished or info.reason is not None:
            return []
        try:
            return self.events(path.name)
        except (NoSuchRecordingError, RecordingError):
            return []

    def reader(self, name: str) -> RecordingReader:
        """An open reader of a finished (or recovered) recording; RecordingError says why not."""
        path = self.resolve(name)
        if path.name.endswith(PART_SUFFIX):
            raise RecordingError(
                f"{name}: unfinished (being written, or left by a crash): recover it to replay it"
            )
        stamp = self._stamp(path)
        with self._lock:
            cached = self._readers.get(path)
            if cached is not None and cached[0] == stamp:
                return cached[1]
        reader = RecordingReader(path)
        with self._lock:
            old = self._readers.get(path)
            self._readers[path] = (stamp, reader)
        if old is not None:
            old[1].close()
        return reader

    def close(self) -> None:
        with self._lock:
            readers, self._readers = self._readers, {}
        for _, reader in readers.values():
            reader.close()
        self.whatif.close()

    # --- events and bookmarks ---------------------------------------------------------------

    def _recording_now(self, name: str) -> Recorder | None:
        """The recorder writing ``name`` now (whose file may be missing: its disk failed)."""
        recorder = self.current()
        if recorder is not None and name in (recorder.path.name, recorder.part_path.name):
            return recorder
        return None

    def events(self, name: str) -> list[LoopEvent]:
        recorder = self._recording_now(name)
        if recorder is not None:
            # In memory: the file has no index yet, or the disk could not take it.
            return sorted(recorder.events, key=lambda e: e.t_ns)
        path = self.resolve(name)
        found = [] if path.name.endswith(PART_SUFFIX) else self.reader(name).events()
        return sorted([*found, *self._bookmarks(path)], key=lambda e: e.t_ns)

    def _bookmarks(self, path: Path) -> list[LoopEvent]:
        side = path.with_name(path.name + BOOKMARKS_SUFFIX)
        if not side.is_file():
            return []
        out = []
        for line in side.read_bytes().splitlines():
            try:
                body = orjson.loads(line)
                out.append(
                    LoopEvent(int(body["t_ns"]), "bookmark", str(body["detail"])[:LABEL_MAX])
                )
            except (orjson.JSONDecodeError, KeyError, TypeError, ValueError):
                continue  # a torn last line
        return out

    def add_bookmark(self, name: str, t_ns: int, label: str) -> LoopEvent:
        event = LoopEvent(t_ns, "bookmark", label[:LABEL_MAX])
        recorder = self._recording_now(name)
        if recorder is not None:
            recorder.record_event(event)
            return event
        path = self.resolve(name)
        side = path.with_name(path.name + BOOKMARKS_SUFFIX)
        with side.open("ab") as out:
            out.write(orjson.dumps(event.as_dict()) + b"\n")
        with self._lock:
            self._infos.pop(path, None)
        return event

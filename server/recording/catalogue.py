"""Recordings on disk (DESIGN.md §7): list them, summarise one, recover what a crash left.

Each is ``finished`` (closed by the console, with its index), ``recovered`` (rebuilt by
``recover`` from what a crash left), ``unfinished`` (a ``.part``: being written, or left by a
crash) or ``damaged`` (not an MCAP file, or cut or garbled where an index should be), with the
reason; a recording from a newer console says so.

A recording being written is ``*.mcap.part``; a finished one is ``*.mcap``. A ``.part`` file has
no summary (it ends wherever the process stopped), so it is read record by record up to the last
complete one. ``recover`` copies those records into a new, finished ``.mcap`` (with its summary
and index, so any MCAP tool opens it) and leaves the ``.part`` as it was: nothing is lost.
"""

from __future__ import annotations

import struct
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

from mcap.exceptions import EndOfFile, McapError
from mcap.reader import make_reader
from mcap.records import Channel, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from server.recording.topics import FORMAT_VERSION

MAGIC = b"\x89MCAP0\r\n"
PART_SUFFIX = ".part"


class RecordingError(ValueError):
    """A file that is not a recording this console can read; the message says why."""


@dataclass(frozen=True, slots=True)
class RecordingInfo:
    path: Path
    finished: bool
    """A ``.mcap`` with its summary (False: a ``.part`` a crash or a kill left)."""
    size_bytes: int
    messages: int
    topics: dict[str, int]
    start_ns: int | None
    end_ns: int | None
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    problem: str | None = None
    """Why reading stopped before the end (a truncated tail), if it did."""

    @property
    def status(self) -> str:
        """``finished``, ``recovered``, ``unfinished`` or ``damaged``."""
        if self.finished:
            return "recovered" if "recovered" in self.metadata else "finished"
        if self.path.name.endswith(PART_SUFFIX) and self.messages:
            return "unfinished"
        return "damaged"

    @property
    def newer_version(self) -> str | None:
        """Why this console cannot replay it, when a newer one wrote it."""
        match = self.metadata.get("match", {})
        try:
            found = int(match.get("format", "1"))
        except ValueError:
            return None
        if found > FORMAT_VERSION:
            return (
                f"written by a newer version (maps-console {match.get('version', '?')}, recording "
                f"format {found}; this console reads up to {FORMAT_VERSION})"
            )
        return None

    @property
    def reason(self) -> str | None:
        """Why it is not a plain finished recording, in one line."""
        return self.newer_version or self.problem

    @property
    def duration_s(self) -> float:
        if self.start_ns is None or self.end_ns is None:
            return 0.0
        return (self.end_ns - self.start_ns) / 1e9

    def as_dict(self) -> dict[str, Any]:
        return {
            "path": str(self.path),
            "finished": self.finished,
            "size_bytes": self.size_bytes,
            "messages": self.messages,
            "status": self.status,
            "reason": self.reason,
            "duration_s": round(self.duration_s, 3),
            "topics": dict(sorted(self.topics.items())),
            "metadata": self.metadata,
            "problem": self.problem,
        }


def open_mcap(path: Path) -> BinaryIO:
    try:
        stream = path.open("rb")
    except FileNotFoundError:
        raise RecordingError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise RecordingError(f"{path}: is a directory, not a recording") from None
    except OSError as error:
        raise RecordingError(f"{path}: {error.strerror}") from None
    if stream.read(len(MAGIC)) != MAGIC:
        stream.close()
        raise RecordingError(f"{path}: not an MCAP file (no MCAP magic at the start)")
    stream.seek(0)
    return stream


def _records(stream: BinaryIO, problems: list[str]) -> Iterator[object]:
    """Every complete record in file order (chunks opened); a damaged or cut tail stops it."""
    reader = StreamReader(stream, validate_crcs=True, record_size_limit=1 << 30)
    try:
        yield from reader.records
    except EndOfFile:
        problems.append("the file ends mid-record (a crash or a kill cut it): read up to there")
    except (McapError, ValueError, struct.error, EOFError) as error:
        problems.append(f"the file is damaged after this point ({type(error).__name__}: {error})")


def info(path: Path) -> RecordingInfo:
    """What a recording holds: messages per topic, time span, metadata."""
    with open_mcap(path) as stream:
        summary = None
        if not path.name.endswith(PART_SUFFIX):
            try:
                summary = make_reader(stream).get_summary()
            except (McapError, ValueError, struct.error, EOFError):
                summary = None  # a damaged summary: read it record by record instead
        if summary is not None and summary.statistics is not None:
            stats = summary.statistics
            topics = {
                summary.channels[cid].topic: count
                for cid, count in stats.channel_message_counts.items()
                if cid in summary.channels
            }
            stream.seek(0)
            metadata = {m.name: dict(m.metadata) for m in make_reader(stream).iter_metadata()}
            return RecordingInfo(
                path,
                True,
                path.stat().st_size,
                stats.message_count,
                topics,
                stats.message_start_time if stats.message_count else None,
                stats.message_end_time if stats.message_count else None,
                metadata,
            )
        stream.seek(0)
        return _scan(path, stream)


def _scan(path: Path, stream: BinaryIO) -> RecordingInfo:
    problems: list[str] = []
    channels: dict[int, str] = {}
    counts: Counter[str] = Counter()
    metadata: dict[str, dict[str, str]] = {}
    start_ns: int | None = None
    end_ns: int | None = None
    for record in _records(stream, problems):
        if isinstance(record, Channel):
            channels[record.id] = record.topic
        elif isinstance(record, Message):
            counts[channels.get(record.channel_id, f"channel {record.channel_id}")] += 1
            start_ns = record.log_time if start_ns is None else min(start_ns, record.log_time)
            end_ns = record.log_time if end_ns is None else max(end_ns, record.log_time)
        elif isinstance(record, Metadata):
            metadata[record.name] = dict(record.metadata)
    return RecordingInfo(
        path,
        False,
        path.stat().st_size,
        sum(counts.values()),
        dict(counts),
        start_ns,
        end_ns,
        metadata,
        problems[0] if problems else None,
    )


def list_recordings(directory: Path) -> list[RecordingInfo]:
    """Every recording in a folder, oldest name first; unreadable files are reported in place."""
    if not directory.is_dir():
        raise RecordingError(f"{directory}: no such folder")
    out = []
    paths = sorted([*directory.glob("*.mcap"), *directory.glob(f"*.mcap{PART_SUFFIX}")])
    for path in paths:
        try:
            out.append(info(path))
        except RecordingError as error:
            out.append(
                RecordingInfo(path, False, path.stat().st_size, 0, {}, None, None, {}, str(error))
            )
    return out


def recover(path: Path, output: Path | None = None) -> RecordingInfo:
    """Copy every complete record of an unfinished recording into a finished ``.mcap``.

    The output is ``path`` without ``.part`` unless given; an existing file is never replaced.
    """
    if output is None:
        name = path.name[: -len(PART_SUFFIX)] if path.name.endswith(PART_SUFFIX) else path.name
        output = path.with_name(name if name != path.name else f"{path.stem}.recovered.mcap")
    if output.exists():
        raise RecordingError(f"{output}: already exists (choose another --output)")
    problems: list[str] = []
    schemas: dict[int, int] = {}
    channels: dict[int, int] = {}
    with open_mcap(path) as stream, output.open("xb") as out:
        writer = Writer(out, compression=CompressionType.ZSTD)
        header_done = False
        for record in _records(stream, problems):
            if isinstance(record, Header):
                writer.start(profile=record.profile, library=record.library)
                header_done = True
                continue
            if not header_done:
                writer.start(profile="", library="maps-console recover")
                header_done = True
            if isinstance(record, Schema) and record.id not in schemas:
                schemas[record.id] = writer.register_schema(
                    record.name, record.encoding, record.data
                )
            elif isinstance(record, Channel) and record.id not in channels:
                channels[record.id] = writer.register_channel(
                    record.topic,
                    record.message_encoding,
                    schemas.get(record.schema_id, 0),
                    dict(record.metadata),
                )
            elif isinstance(record, Message) and record.channel_id in channels:
                writer.add_message(
                    channels[record.channel_id],
                    log_time=record.log_time,
                    data=record.data,
                    publish_time=record.publish_time,
                    sequence=record.sequence,
                )
            elif isinstance(record, Metadata):
                writer.add_metadata(record.name, dict(record.metadata))
        if not header_done:
            writer.start(profile="", library="maps-console recover")
        writer.add_metadata(
            "recovered", {"from": path.name, "problem": problems[0] if problems else ""}
        )
        writer.finish()  # type: ignore[no-untyped-call]  # mcap: unannotated
    recovered = info(output)
    return RecordingInfo(
        recovered.path,
        recovered.finished,
        recovered.size_bytes,
        recovered.messages,
        recovered.topics,
        recovered.start_ns,
        recovered.end_ns,
        recovered.metadata,
        problems[0] if problems else None,
    )

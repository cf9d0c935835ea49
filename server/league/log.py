"""SSL log files: the league's game log format, read by an index and written record by record.

The format: the 12 bytes ``SSL_LOG_FILE``, an int32 version (1), then records of int64 receive
time (ns), int32 message type, int32 payload size and the payload, all big-endian. ``.log.gz``
is the same, gzipped. Opening builds the index once (offset, time, type per record) over a memory
map, so a long game is never loaded whole; a gzipped log is first unpacked, once, to a temporary
file. A log cut short (a crash, a copy in progress) reads up to its last complete record.
"""

from __future__ import annotations

import gzip
import mmap
import struct
import tempfile
import zlib
from dataclasses import dataclass
from enum import IntEnum
from pathlib import Path
from typing import BinaryIO, Self

import numpy as np
import numpy.typing as npt

MAGIC = b"SSL_LOG_FILE"
VERSION = 1
_HEADER = struct.Struct(">12si")
_RECORD = struct.Struct(">qii")
_GEOMETRY_FIRST = 0x12
"""A vision packet whose first byte is field 2's tag (length-delimited) opens with geometry."""


class MessageType(IntEnum):
    BLANK = 0
    UNKNOWN = 1
    SSL_VISION_2010 = 2
    SSL_REFBOX_2013 = 3
    SSL_VISION_2014 = 4
    SSL_VISION_TRACKER_2020 = 5
    SSL_INDEX_2021 = 6


VISION_TYPES = (MessageType.SSL_VISION_2014,)
REFEREE_TYPES = (MessageType.SSL_REFBOX_2013,)


class _Closes:
    """``with`` closes it."""

    def close(self) -> None:
        raise NotImplementedError

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class LogError(ValueError):
    """A file that is not an SSL log; the message says why."""


@dataclass(frozen=True, slots=True)
class LogRecord:
    t_ns: int
    type: int
    payload: bytes


class SslLog(_Closes):
    """An SSL log opened by its index: records by position or by time."""

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self._unpacked: BinaryIO | None = None
        try:
            self._file = self._open(self.path)
        except OSError as error:
            raise LogError(f"{self.path}: cannot read ({error.strerror or error})") from None
        try:
            self._map = mmap.mmap(self._file.fileno(), 0, access=mmap.ACCESS_READ)
        except ValueError:  # an empty file
            self._file.close()
            raise LogError(f"{self.path}: empty, not an SSL log") from None
        try:
            self._index()
        except LogError:
            self.close()
            raise

    def _open(self, path: Path) -> BinaryIO:
        if path.suffix != ".gz":
            return path.open("rb")
        unpacked = tempfile.TemporaryFile()  # noqa: SIM115 (the log holds it open)
        try:
            _gunzip(path, unpacked)
        except zlib.error as error:
            unpacked.close()
            raise LogError(f"{path}: not a gzip file ({error})") from None
        unpacked.flush()
        return unpacked

    def _index(self) -> None:
        data, end = self._map, len(self._map)
        if end < _HEADER.size:
            raise LogError(f"{self.path}: too short for an SSL log header")
        magic, version = _HEADER.unpack_from(data, 0)
        if magic != MAGIC:
            raise LogError(f"{self.path}: not an SSL log (no SSL_LOG_FILE header)")
        if version != VERSION:
            raise LogError(f"{self.path}: SSL log version {version}, this reader knows {VERSION}")
        self.version = version
        offsets: list[int] = []
        times: list[int] = []
        types: list[int] = []
        geometry: list[int] = []
        pos, unpack, head = _HEADER.size, _RECORD.unpack_from, _RECORD.size
        self.problem: str | None = None
        while pos + head <= end:
            t_ns, kind, size = unpack(data, pos)
            if size < 0 or pos + head + size > end:
                self.problem = f"record {len(offsets)} at byte {pos} is cut short"
                break
            if size and kind in VISION_TYPES and data[pos + head] == _GEOMETRY_FIRST:
                geometry.append(len(offsets))
            offsets.append(pos)
            times.append(t_ns)
            types.append(kind)
            pos += head + size
        else:
            if pos != end:
                self.problem = f"{end - pos} bytes after the last record"
        self.offsets: npt.NDArray[np.int64] = np.array(offsets, dtype=np.int64)
        self.times_ns: npt.NDArray[np.int64] = np.array(times, dtype=np.int64)
        self.types: npt.NDArray[np.int32] = np.array(types, dtype=np.int32)
        self.geometry_records: npt.NDArray[np.int64] = np.array(geometry, dtype=np.int64)
        # Receive times may step back a little (several senders): search on the running maximum.
        self._search_ns = np.maximum.accumulate(self.times_ns) if times else self.times_ns

    @property
    def truncated(self) -> bool:
        return self.problem is not None

    def __len__(self) -> int:
        return len(self.offsets)

    @property
    def start_ns(self) -> int | None:
        return int(self.times_ns[0]) if len(self) else None

    @property
    def end_ns(self) -> int | None:
        return int(self._search_ns[-1]) if len(self) else None

    def record(self, i: int) -> LogRecord:
        pos = int(self.offsets[i])
        t_ns, kind, size = _RECORD.unpack_from(self._map, pos)
        start = pos + _RECORD.size
        return LogRecord(t_ns, kind, self._map[start : start + size])

    def index_at(self, t_ns: int) -> int:
        """The last record received at or before ``t_ns`` (-1: before the first)."""
        return int(np.searchsorted(self._search_ns, t_ns, side="right")) - 1

    def index_after(self, t_ns: int) -> int:
        """The first record received at or after ``t_ns`` (len: after the last)."""
        return int(np.searchsorted(self._search_ns, t_ns, side="left"))

    def positions_of(self, types: tuple[int, ...]) -> npt.NDArray[np.int64]:
        """The positions of every record of one of ``types``, in order."""
        return np.flatnonzero(np.isin(self.types, types)).astype(np.int64)

    def close(self) -> None:
        self._map.close()
        self._file.close()


def _gunzip(path: Path, out: BinaryIO) -> None:
    """Unpack a gzip file, all its members, up to wherever it ends: a cut stream gives what
    was there before the cut (the reader then stops at the last whole record)."""
    inflate = zlib.decompressobj(wbits=31)
    with path.open("rb") as packed:
        while chunk := packed.read(1 << 20):
            while chunk:
                out.write(inflate.decompress(chunk))
                chunk = inflate.unused_data
                if inflate.eof:
                    inflate = zlib.decompressobj(wbits=31)
                else:
                    break
    out.write(inflate.flush())


class SslLogWriter(_Closes):
    """Writes an SSL log (gzipped when the name ends in ``.gz``), record by record."""

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self._file: BinaryIO = (
            gzip.open(self.path, "wb")  # type: ignore[assignment]  # noqa: SIM115
            if self.path.suffix == ".gz"
            else self.path.open("wb")
        )
        self._file.write(_HEADER.pack(MAGIC, VERSION))
        self.records = 0

    def write(self, t_ns: int, kind: int, payload: bytes) -> None:
        self._file.write(_RECORD.pack(t_ns, kind, len(payload)))
        self._file.write(payload)
        self.records += 1

    def close(self) -> None:
        self._file.close()

"""The run's journal: a JSONL file, one line per finished job, written as each one finishes.

The first line holds the run's configuration; a run started again with the same configuration
reads the finished jobs back instead of playing them again. A line cut short by a kill is
dropped (its job simply runs again).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, TextIO


class JournalError(ValueError):
    """A journal that belongs to another run or cannot be read; the message says which."""


def _differences(a: dict[str, Any], b: dict[str, Any]) -> list[str]:
    return sorted(key for key in a.keys() | b.keys() if a.get(key) != b.get(key))


class Journal:
    """Append-only results of one run, keyed by job key."""

    def __init__(self, path: Path, config: dict[str, Any]) -> None:
        self.path = path
        self.results: dict[str, dict[str, Any]] = {}
        self.events: list[dict[str, Any]] = []
        self._file: TextIO | None = None
        self._open(config)

    def _open(self, config: dict[str, Any]) -> None:
        good = b""
        if self.path.exists():
            try:
                data = self.path.read_bytes()
            except OSError as error:
                raise JournalError(f"{self.path}: cannot read it ({error.strerror})") from None
            lines = data.split(b"\n")
            # Everything up to the last newline was written whole; the tail may be cut short.
            good = data[: len(data) - len(lines[-1])]
            records = self._parse(lines[:-1])
            if records:
                header = records[0]
                if header.get("kind") != "header":
                    raise JournalError(f"{self.path}: not a tune journal (no header line)")
                diff = _differences(header["config"], config)
                if diff:
                    raise JournalError(
                        f"{self.path} holds a run with another configuration "
                        f"({', '.join(diff)} differ); choose another --out or remove it"
                    )
                for record in records[1:]:
                    if record.get("kind") == "result":
                        self.results[record["key"]] = record
                    elif record.get("kind") == "event":
                        self.events.append(record)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self.path.open("r+b" if self.path.exists() else "wb") as handle:
                handle.truncate(len(good))  # drop a line cut short
            self._file = self.path.open("a", encoding="utf-8")
        except OSError as error:
            raise JournalError(f"{self.path}: cannot write it ({error.strerror})") from None
        if not good:
            self._write({"kind": "header", "config": config})

    def _parse(self, lines: list[bytes]) -> list[dict[str, Any]]:
        records = []
        for number, line in enumerate(lines, start=1):
            try:
                record = json.loads(line)
            except (json.JSONDecodeError, UnicodeDecodeError):
                raise JournalError(f"{self.path}: line {number} is not JSON") from None
            if not isinstance(record, dict):
                raise JournalError(f"{self.path}: line {number} is not an object")
            records.append(record)
        return records

    def _write(self, record: dict[str, Any]) -> None:
        assert self._file is not None
        self._file.write(json.dumps(record) + "\n")
        self._file.flush()
        os.fsync(self._file.fileno())

    def add_result(self, record: dict[str, Any]) -> None:
        record = {"kind": "result", **record}
        self.results[record["key"]] = record
        self._write(record)

    def add_event(self, record: dict[str, Any]) -> None:
        record = {"kind": "event", **record}
        self.events.append(record)
        self._write(record)

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

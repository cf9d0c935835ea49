"""The one reader of the files a person hands the console (world snapshots, calibrations, images):
only regular files (a FIFO would block for ever), of a bounded size, as UTF-8 text or one
UserError naming the file and the problem, never a traceback; and the JSON in them, with nesting
bounded and the values quoted in messages cut short."""

from __future__ import annotations

import json
import os
import stat
import sys
from collections.abc import Callable
from pathlib import Path

from server.errors import UserError

MAX_TEXT_FILE_BYTES = 4 * 1024 * 1024
"""A world of 255 robots and 255 opponents is about 40 KB; a calibration about 10 KB."""
SHOWN_CHARS = 60
"""How much of a rejected value an error message quotes."""


class TextFileError(ValueError):
    """A file that cannot be read; the message says why (without the path)."""


def read_text_file(path: str | Path, what: str = "", max_bytes: int = MAX_TEXT_FILE_BYTES) -> str:
    """The UTF-8 text of ``path`` (``-``: standard input); ``what`` names the file's role in
    the message (``calibration camera.json: cannot read (no such file)``)."""
    label = f"{what} {path}" if what else str(path)
    try:
        if str(path) == "-":
            data = sys.stdin.buffer.read(max_bytes + 1)
            if len(data) > max_bytes:
                raise TextFileError(f"more than {max_bytes} bytes; at most {max_bytes} are read")
        else:
            data = read_regular_file(path, max_bytes)
        return data.decode("utf-8")
    except TextFileError as error:
        raise UserError(f"{label}: {error}") from None
    except UnicodeDecodeError:
        raise UserError(f"{label}: not UTF-8 text") from None


def read_regular_file(path: str | Path, max_bytes: int) -> bytes:
    """The bytes of a regular file of at most ``max_bytes``; ``TextFileError`` otherwise."""
    try:
        # O_NONBLOCK: opening a FIFO with no writer must not wait for one.
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except FileNotFoundError:
        raise TextFileError("cannot read (no such file)") from None
    except IsADirectoryError:
        raise TextFileError("cannot read (a directory, not a file)") from None
    except OSError as error:
        raise TextFileError(f"cannot read ({error.strerror or error})") from None
    with os.fdopen(fd, "rb") as stream:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise TextFileError("cannot read (a directory, not a file)")
        if not stat.S_ISREG(info.st_mode):
            raise TextFileError("not a regular file (a pipe or a device?)")
        if info.st_size > max_bytes:
            raise TextFileError(f"{info.st_size} bytes; at most {max_bytes} are read")
        data = stream.read(max_bytes + 1)
    if len(data) > max_bytes:  # it grew while we read
        raise TextFileError(f"more than {max_bytes} bytes; at most {max_bytes} are read")
    return data


def parse_json(text: str, parse_constant: Callable[[str], object] | None = None) -> object:
    """JSON text as Python values; malformed or too deeply nested text is one ``ValueError``."""
    try:
        return json.loads(text, parse_constant=parse_constant)
    except json.JSONDecodeError as error:
        raise ValueError(
            f"malformed JSON at line {error.lineno} column {error.colno}: {error.msg}"
        ) from None
    except RecursionError:
        raise ValueError("JSON nested too deeply") from None


def shown(value: object, limit: int = SHOWN_CHARS) -> str:
    """``value`` as JSON for a message, at most about ``limit`` characters."""
    if isinstance(value, str) and len(value) > limit:
        return json.dumps(value[:limit])[:-1] + f'..." ({len(value)} characters)'
    if isinstance(value, list | dict) and len(value) > 8:
        kind = "a list" if isinstance(value, list) else "an object"
        return f"{kind} of {len(value)} items"
    try:
        text = json.dumps(value)
    except (TypeError, ValueError, RecursionError):
        text = repr(type(value).__name__)
    return text if len(text) <= limit else text[:limit] + "..."


def clipped(message: str, limit: int = 400) -> str:
    """A message cut to ``limit`` characters (the last safeguard before it reaches a person)."""
    return message if len(message) <= limit else message[:limit] + f"... ({len(message)} chars)"

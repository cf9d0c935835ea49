"""The one reader of the text files a person hands the console (world snapshots, calibrations):
UTF-8 text or one UserError naming the file and the problem, never a traceback."""

from __future__ import annotations

import sys
from pathlib import Path

from server.errors import UserError


def read_text_file(path: str | Path, what: str = "") -> str:
    """The UTF-8 text of ``path`` (``-``: standard input); ``what`` names the file's role in
    the message (``calibration camera.json: cannot read (no such file)``)."""
    label = f"{what} {path}" if what else str(path)
    if str(path) == "-":
        return sys.stdin.read()
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UserError(f"{label}: cannot read (no such file)") from None
    except IsADirectoryError:
        raise UserError(f"{label}: cannot read (a directory, not a file)") from None
    except UnicodeDecodeError:
        raise UserError(f"{label}: not UTF-8 text") from None
    except OSError as error:
        raise UserError(f"{label}: cannot read ({error.strerror})") from None

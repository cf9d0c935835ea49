"""Named parameter presets: JSON files in one folder, saved and loaded from the dashboard.

A preset is ``{"name": ..., "params": {name: value}}`` holding only the values that differ
from the defaults (a tune's preset adds ``"tuned"``: what it was tuned on and how it scored);
loading one checks every value against the planner's schema first.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

from server.maps.params import DEFAULT_PARAMS, ParamError, Params

NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,39}$")
SUFFIX = ".json"


class PresetError(ValueError):
    """A preset that cannot be saved or loaded; the message names the problem."""


def check_name(name: str) -> str:
    if not NAME.match(name) or ".." in name:
        raise PresetError(
            f"preset name {name[:60]!r}: use 1-40 letters, digits, '_', '-' or '.', "
            "starting with a letter or digit"
        )
    return name


class PresetStore:
    """The preset files of one folder (created on the first save)."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder

    def names(self) -> list[str]:
        if not self.folder.is_dir():
            return []
        return sorted(
            p.name[: -len(SUFFIX)]
            for p in self.folder.iterdir()
            if p.name.endswith(SUFFIX) and p.is_file() and NAME.match(p.name[: -len(SUFFIX)])
        )

    def save(self, name: str, params: Params, tuned: dict[str, Any] | None = None) -> Path:
        """Write the preset; ``tuned`` records how a tune found it (its simulator profile,
        objective and held-out verdict). Loading reads only ``params``."""
        path = self.folder / (check_name(name) + SUFFIX)
        body: dict[str, Any] = {"name": name, "params": params.changed()}
        if tuned is not None:
            body["tuned"] = tuned
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            partial = path.with_suffix(".json.tmp")
            partial.write_text(json.dumps(body, indent=2) + "\n")
            os.replace(partial, path)  # a reader never sees half a file
        except OSError as error:
            raise PresetError(f"preset {name}: cannot write it ({error.strerror})") from None
        return path

    def load(self, name: str) -> Params:
        """The preset's parameters (defaults for those it does not name)."""
        path = self.folder / (check_name(name) + SUFFIX)
        try:
            text = path.read_text()
        except FileNotFoundError:
            raise PresetError(f"no preset named {name!r}") from None
        except (OSError, UnicodeDecodeError) as error:
            raise PresetError(f"preset {name}: cannot read it ({error})") from None
        try:
            body: Any = json.loads(text)
        except json.JSONDecodeError as error:
            raise PresetError(
                f"preset {name}: not JSON ({error.msg} at line {error.lineno})"
            ) from None
        values = body.get("params") if isinstance(body, dict) else None
        if not isinstance(values, dict):
            raise PresetError(f'preset {name}: expected {{"params": {{name: value}}}}')
        try:
            return DEFAULT_PARAMS.updated(values)
        except ParamError as error:
            raise PresetError(f"preset {name}: {error}") from None

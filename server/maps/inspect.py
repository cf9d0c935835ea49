"""Inspection keys: how a client names one working field of the planner (``kick_to``), one
robot's field (``attack_goto/3``) or one element of it (``attack_goto/3:clear path``), and the
grid such a key picks out of an ``Inspection``. The stream, the hover probe and the 3D view
speak these keys (docs/console.md, "Field keys")."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from server.maps.fields import WorkingField
from server.maps.planner import Inspection

FIELD_KINDS = ("action_selection", "kick_to", "attack_goto", "defend_goto")
PER_ROBOT = ("attack_goto", "defend_goto")
KEY_FORMAT = "<field>[/<robot>][:<element>], e.g. attack_goto/3:clear path"
_KEY = re.compile(
    r"^(?P<kind>[a-z_]+)(?:/(?P<robot>\d{1,3}))?(?::(?P<element>[A-Za-z0-9 _-]{1,40}))?$"
)


class FieldKeyError(ValueError):
    """A field key that cannot be one; the message says why."""


@dataclass(frozen=True, slots=True)
class FieldKey:
    """A working field (``kick_to``), a robot's field (``attack_goto/3``) or one element of it
    (``attack_goto/3:clear path``)."""

    kind: str
    robot: int | None = None
    element: str | None = None

    @property
    def field_id(self) -> tuple[str, int | None]:
        """The working field this key reads (its elements come with it, at no extra cost)."""
        return (self.kind, self.robot)

    def __str__(self) -> str:
        text = self.kind if self.robot is None else f"{self.kind}/{self.robot}"
        return text if self.element is None else f"{text}:{self.element}"


def parse_field_key(text: object) -> FieldKey:
    if not isinstance(text, str):
        raise FieldKeyError(f"a field key must be a string, got {json.dumps(text)}")
    match = _KEY.match(text)
    if match is None or match["kind"] not in FIELD_KINDS:
        raise FieldKeyError(
            f"{text!r}: expected <field>[/<robot>][:<element>] with field one of "
            f"{', '.join(FIELD_KINDS)}"
        )
    kind, robot = match["kind"], match["robot"]
    if kind in PER_ROBOT and robot is None:
        raise FieldKeyError(f"{text!r}: {kind} is per robot; ask for {kind}/<id>")
    if kind not in PER_ROBOT and robot is not None:
        raise FieldKeyError(f"{text!r}: {kind} is one field for the team, without a robot")
    return FieldKey(kind, None if robot is None else int(robot), match["element"])


def select_grid(fields: Inspection, key: FieldKey) -> npt.NDArray[np.float64] | None:
    """The grid ``key`` names in an inspection, or None when this tick has no such field."""
    found = select_field(fields, key)
    if found is None:
        return None
    if key.element is None:
        return found.total
    return next((grid for name, grid in found.elements if name == key.element), None)


def select_field(fields: Inspection, key: FieldKey) -> WorkingField | None:
    """The working field ``key`` belongs to (elements included), or None."""
    found: WorkingField | None
    if key.kind == "action_selection":
        found = fields.action_selection
    elif key.kind == "kick_to":
        found = fields.kick_to
    else:
        per_robot = fields.attack_goto if key.kind == "attack_goto" else fields.defend_goto
        found = per_robot.get(key.robot if key.robot is not None else -1)
    return found

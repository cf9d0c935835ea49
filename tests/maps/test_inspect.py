"""Inspection keys: how clients name a working field, a robot's field or one element."""

from __future__ import annotations

import pytest

from server.maps.inspect import FieldKey, FieldKeyError, parse_field_key, select_grid
from server.maps.params import DEFAULT_PARAMS
from server.maps.planner import inspect_fields
from tests.maps.worlds import team, world


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("kick_to/2", "without a robot"),
        ("attack_goto", "per robot"),
        ("potential", "expected"),
        (7, "must be a string"),
        ("attack_goto/1:" + "x" * 80, "expected"),
    ],
)
def test_bad_field_keys_are_named(text: object, why: str) -> None:
    with pytest.raises(FieldKeyError, match=why):
        parse_field_key(text)


@pytest.mark.parametrize("text", ["kick_to", "attack_goto/2", "defend_goto/3:clear path"])
def test_a_key_prints_back_as_itself(text: str) -> None:
    assert str(parse_field_key(text)) == text


def test_a_key_selects_its_field_element_or_nothing() -> None:
    fields = inspect_fields(
        world((0.5, 0.1), team((-0.6, 0.3), (0.2, -0.4), (0.8, 0.2))), DEFAULT_PARAMS
    )
    assert fields.kick_to is not None
    assert select_grid(fields, FieldKey("kick_to")) is fields.kick_to.total
    name, element = fields.kick_to.elements[0]
    assert select_grid(fields, FieldKey("kick_to", element=name)) is element
    assert select_grid(fields, FieldKey("kick_to", element="no such element")) is None
    robot = next(iter(fields.attack_goto))
    assert select_grid(fields, FieldKey("attack_goto", robot)) is fields.attack_goto[robot].total
    assert select_grid(fields, FieldKey("attack_goto", 99)) is None


def test_only_the_fields_asked_for_are_computed_and_they_equal_the_full_inspection() -> None:
    here = world((0.5, 0.1), team((-0.6, 0.3), (0.2, -0.4), (0.8, 0.2)))
    every = inspect_fields(here, DEFAULT_PARAMS)
    robot = next(iter(every.attack_goto))
    asked = inspect_fields(
        here, DEFAULT_PARAMS, wanted={parse_field_key(f"attack_goto/{robot}").field_id}
    )
    assert asked.kick_to is None and asked.action_selection is None and asked.defend_goto == {}
    assert list(asked.attack_goto) == [robot]
    assert (asked.attack_goto[robot].total == every.attack_goto[robot].total).all()
    assert inspect_fields(here, DEFAULT_PARAMS, wanted=frozenset()) == inspect_fields(
        here, DEFAULT_PARAMS, wanted=False
    )

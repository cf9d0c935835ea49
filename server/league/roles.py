"""Roles for a team of any size, so league teams (6 in division B, 11 in division A) get the
paper's five field positions repeated (docs/conventions.md, docs/league.md).

The goalie is the referee's goalkeeper id when the referee has said, else the lowest id; the
other robots, in id order, take the roles of ``field_roles``. Ids are what league vision reports,
so the assignment is stable while the same robots are on the field.
"""

from __future__ import annotations

from collections.abc import Iterable

from server.world import Role

_FIRST_FIVE = (Role.DEFENDER, Role.LEFT_WING, Role.RIGHT_WING, Role.CENTRE)
_REPEAT = (Role.DEFENDER, Role.CENTRE, Role.LEFT_WING, Role.RIGHT_WING)


def field_roles(n: int) -> tuple[Role, ...]:
    """The roles of ``n`` field robots (the goalie not counted).

    Four field robots are the paper's team (defender, two wings, centre); more repeat defender,
    centre, left wing, right wing in turn: five (division B) adds a second defender, ten
    (division A) plays three defenders, two wings a side and three centres."""
    if n < 0:
        raise ValueError(f"a team cannot have {n} field robots")
    return tuple(
        _FIRST_FIVE[i] if i < len(_FIRST_FIVE) else _REPEAT[(i - len(_FIRST_FIVE)) % 4]
        for i in range(n)
    )


def assign_roles(ids: Iterable[int], goalie_id: int | None = None) -> dict[int, Role]:
    """Each robot's role: the goalie (``goalie_id`` if it is on the field, else the lowest id),
    then the field roles in id order."""
    ordered = sorted(set(ids))
    if not ordered:
        return {}
    goalie = goalie_id if goalie_id in ordered else ordered[0]
    rest = [i for i in ordered if i != goalie]
    roles = {goalie: Role.GOALIE}
    roles.update(zip(rest, field_roles(len(rest)), strict=True))
    return roles

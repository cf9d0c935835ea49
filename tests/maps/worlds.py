"""World builders and hypothesis strategies shared by the planner tests."""

from __future__ import annotations

from hypothesis import strategies as st

from server.field import FieldSpec
from server.maps.params import PARAM_SPECS, Params
from server.world import Ball, HomeRobot, Opponent, Role, WorldState

FIELD_ROLES = (Role.DEFENDER, Role.LEFT_WING, Role.RIGHT_WING, Role.CENTRE)


def team(*positions: tuple[float, float], goalie: tuple[float, float] | None = (-1.25, 0.0)):
    """Home robots: the goalie (id 0) then field robots with ids 1.. in FIELD_ROLES order."""
    robots = []
    if goalie is not None:
        robots.append(HomeRobot(0, goalie[0], goalie[1], 0.0, Role.GOALIE))
    for i, (x_m, y_m) in enumerate(positions):
        robots.append(HomeRobot(i + 1, x_m, y_m, 0.0, FIELD_ROLES[i % len(FIELD_ROLES)]))
    return tuple(robots)


def world(
    ball: tuple[float, float] | None,
    home: tuple[HomeRobot, ...],
    opponents: tuple[tuple[float, float], ...] = (),
    field: FieldSpec | None = None,
) -> WorldState:
    return WorldState(
        ball=None if ball is None else Ball(*ball),
        home=home,
        opponents=tuple(Opponent(x, y) for x, y in opponents),
        field=field or FieldSpec(),
    )


def _point(spec: FieldSpec, margin_m: float = 0.05) -> st.SearchStrategy[tuple[float, float]]:
    return st.tuples(
        st.floats(-spec.half_length_m + margin_m, spec.half_length_m - margin_m),
        st.floats(-spec.half_width_m + margin_m, spec.half_width_m - margin_m),
    )


@st.composite
def worlds(draw: st.DrawFn, *, max_home: int = 11, max_opponents: int = 11) -> WorldState:
    nx = draw(st.integers(4, 64))
    ny = draw(st.integers(4, 40))
    spec = FieldSpec(nx=nx, ny=ny)
    n_home = draw(st.integers(0, max_home))
    with_goalie = draw(st.booleans())
    home = []
    for i in range(n_home):
        x_m, y_m = draw(_point(spec))
        role = Role.GOALIE if (i == 0 and with_goalie) else draw(st.sampled_from(FIELD_ROLES))
        home.append(HomeRobot(i * 3 + 1, x_m, y_m, 0.0, role))
    opponents = [Opponent(*draw(_point(spec))) for _ in range(draw(st.integers(0, max_opponents)))]
    ball = draw(st.one_of(st.none(), _point(spec, 0.02)))
    return WorldState(
        ball=None if ball is None else Ball(*ball),
        home=tuple(home),
        opponents=tuple(opponents),
        field=spec,
    )


@st.composite
def params_sets(draw: st.DrawFn) -> Params:
    """Random parameter sets within the schema's bounds (some left at their defaults)."""
    changes = {}
    for spec in PARAM_SPECS:
        if draw(st.booleans()):
            changes[spec.name] = draw(st.floats(spec.min, spec.max))
    # Radii and falloffs of zero are outside every bound; nothing else to exclude.
    return Params().updated(changes)

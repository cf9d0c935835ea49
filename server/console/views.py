"""Loop values as API messages: a tick as the ``State`` body, the loop as ``Health``."""

from __future__ import annotations

import time

from server import __version__
from server.console import schemas
from server.console.runtime import Console
from server.console.ticks import SimStatus, Tick
from server.console.wire import FRAME_FORMAT, PROTOCOL_VERSION
from server.field import FieldSpec
from server.maps.inspect import FIELD_KINDS, KEY_FORMAT, PER_ROBOT, FieldKey, select_field
from server.maps.params import Params, params_schema
from server.maps.planner import inspect_fields, plan_step
from server.snapshot import FIELD_KEYS, plan_to_dict, world_to_dict
from server.world import Role


def sim_state(sim: SimStatus | None) -> schemas.SimState | None:
    if sim is None:
        return None
    return schemas.SimState(
        paused=sim.paused,
        speed=sim.speed,
        opponents=sim.opponents,
        failed=list(sim.failed),
        clock_s=round(sim.clock_s, 3),
        goals_for=sim.goals_for,
        goals_against=sim.goals_against,
        holding=sim.holding,
        truth=world_to_dict(sim.truth),
    )


def state(console: Console, tick: Tick) -> schemas.State:
    return schemas.State(
        seq=tick.seq,
        t_ns=tick.t_ns,
        state=tick.state.value,
        coordination=tick.coordination,
        sent=tick.sent,
        world={**world_to_dict(tick.world), "t_ns": tick.world.t_ns},
        plan=None if tick.plan is None else plan_to_dict(tick.plan),
        timings={k: schemas.StageTiming(**v.as_dict()) for k, v in tick.timings.items()},
        loop_hz=round(tick.loop_hz, 2),
        radio=tick.radio.as_dict(),
        vision=tick.vision.as_dict(),
        sim=sim_state(tick.sim),
        events=[schemas.Event(**e.as_dict()) for e in console.loop.recent_events()],
    )


def health(console: Console) -> schemas.Health:
    loop = console.loop
    tick = loop.latest
    stale = tick is None or tick.vision.stale
    link_up = tick is not None and tick.radio.link_up
    alive = loop.running
    recorder = console.recorder
    clients, lagging = console.hub.lag()
    recorder_health = None if recorder is None else recorder.health()
    alarms = (
        [] if recorder_health is None or recorder_health.alarm is None else [recorder_health.alarm]
    )
    reasons = [] if alive else ["loop: stopped"]
    if stale:
        reasons.append("vision: no fresh frame")
    if not link_up:
        error = None if tick is None else tick.radio.last_error
        reasons.append(f"radio: {error or 'link down'}")
    reasons.extend(f"recorder: {alarm}" for alarm in alarms)
    return schemas.Health(
        status="degraded" if reasons else "ok",
        reasons=reasons,
        version=__version__,
        source=console.source_name,
        radio=console.settings.radio,
        state=loop.state.value,
        loop_hz=round(loop.timings.rate_hz(), 2),
        ticks=loop.seq,
        vision_stale=stale,
        radio_link_up=link_up,
        loop_alive=alive,
        loop_errors=loop.errors,
        recording=None if recorder is None else recorder.path.name,
        recorder=None
        if recorder_health is None
        else schemas.RecorderHealth(**recorder_health.as_dict()),
        alarms=alarms,
        uptime_s=round((time.monotonic_ns() - console.started_ns) / 1e9, 3),
        stream_clients=clients,
        stream_lagging=lagging,
    )


def review_health(started_ns: int) -> schemas.Health:
    """Review mode (``maps-console replay``): recordings only, nothing live to be unwell."""
    return schemas.Health(
        status="ok",
        version=__version__,
        source="review",
        radio="none",
        state="review",
        loop_hz=0.0,
        ticks=0,
        vision_stale=False,
        radio_link_up=False,
        loop_alive=False,
        loop_errors=0,
        recording=None,
        mode="review",
        uptime_s=round((time.monotonic_ns() - started_ns) / 1e9, 3),
        stream_clients=0,
        stream_lagging=0,
    )


def params(console: Console) -> schemas.ParamsOut:
    return schemas.ParamsOut(
        params=[schemas.ParamSpecOut(**p) for p in params_schema(console.loop.params)]
    )


def hello(console: Console) -> schemas.Hello:
    loop = console.loop
    tick = loop.latest
    spec = tick.world.field if tick is not None else loop.pipeline.tracker.field
    return hello_for(spec, loop.params, tick)


def hello_for(spec: FieldSpec, weights: Params, tick: Tick | None) -> schemas.Hello:
    """The stream's hello for a field, the weights in force and the newest tick (live or
    replayed: both streams start the same way)."""
    ids = sorted(r.id for r in tick.world.home) if tick is not None else []
    return schemas.Hello(
        protocol=PROTOCOL_VERSION,
        field=schemas.FieldInfo(**{key: getattr(spec, key) for key in FIELD_KEYS}),
        params=[schemas.ParamSpecOut(**p) for p in params_schema(weights)],
        fields=schemas.FieldCatalogue(
            kinds=list(FIELD_KINDS),
            per_robot=list(PER_ROBOT),
            robots=ids,
            elements=_element_names(tick),
            key=KEY_FORMAT,
            subscribe=schemas.Subscribe(type="subscribe", fields=["kick_to"]),
        ),
        frame_format=FRAME_FORMAT,
    )


def _element_names(tick: Tick | None) -> dict[str, list[str]]:
    """Each working field's element names, as the planner builds them for the latest world."""
    if tick is None or tick.world.ball is None or not tick.world.home:
        return {}
    first = next((r.id for r in tick.world.home if r.role is not Role.GOALIE), None)
    kinds = {("action_selection", None), ("kick_to", None)}
    fields = inspect_fields(
        tick.world, tick.params, wanted=kinds | {("attack_goto", first), ("defend_goto", first)}
    )
    out: dict[str, list[str]] = {}
    for kind, found in (
        ("action_selection", fields.action_selection),
        ("kick_to", fields.kick_to),
        ("attack_goto", next(iter(fields.attack_goto.values()), None)),
        ("defend_goto", next(iter(fields.defend_goto.values()), None)),
    ):
        if found is not None:
            out[kind] = [name for name, _ in found.elements]
    return out


class NoSuchFieldError(LookupError):
    """The tick has no such working field or element; the message says which."""


def field_detail(tick: Tick, key: FieldKey) -> schemas.FieldDetail:
    """One working field of ``tick`` exactly, by element, for the hover probe: planned again
    from the tick's world, weights and the memory going into it, as the loop inspects a field,
    so live and replayed ticks both show what the stream drew."""
    fields = plan_step(tick.world, tick.params, tick.memory, inspect={key.field_id}).fields
    found = None if fields is None else select_field(fields, key)
    if found is None:
        raise NoSuchFieldError(f"{key}: no such field this tick")
    elements = {name: grid.round(4).tolist() for name, grid in found.elements}
    if key.element is not None and key.element not in elements:
        raise NoSuchFieldError(f"{key}: no element {key.element!r}")
    return schemas.FieldDetail(
        key=str(key),
        seq=tick.seq,
        chosen=found.chosen,
        total=found.total.round(4).tolist(),
        elements=elements,
    )


def control(console: Console) -> schemas.ControlOut:
    """The match's control state; call it in the loop's thread (through ``loop.call``)."""
    loop = console.loop
    return schemas.ControlOut(
        state=loop.state.value, coordination=loop.coordination, sim=sim_state(loop.sim_status())
    )

"""What the dashboard needs beyond DESIGN.md §4: its settings, a token check, exact field values
for the hover probe, the parameter change log and named presets."""

from __future__ import annotations

import time
from typing import Annotated

from fastapi import APIRouter, HTTPException, Path, Query, Request, status

from server import __version__
from server.console import schemas, views
from server.console.presets import PresetError, PresetStore
from server.console.routes.deps import Authorised, ConsoleDep, in_loop
from server.maps.inspect import FieldKeyError, parse_field_key
from server.sim.live import MAX_SPEED
from server.sim.opponents import LAYOUTS

router = APIRouter(prefix="/api", tags=["dashboard"])
PresetName = Annotated[str, Path(min_length=1, max_length=40)]


@router.get("/dashboard")
def dashboard(request: Request, console: ConsoleDep) -> schemas.DashboardInfo:
    """The dashboard's settings: opposition presets, speed bound, the 3D view's address."""
    viser = getattr(request.app.state, "viser", None)
    return schemas.DashboardInfo(
        version=__version__,
        opponents=list(LAYOUTS),
        max_speed=MAX_SPEED,
        simulator=console.loop.sim is not None,
        viser_url=None if viser is None else viser.url,
    )


@router.get("/session", dependencies=Authorised)
def session() -> schemas.Session:
    """200 when the token is right (the dashboard enables its controls), 401 otherwise."""
    return schemas.Session(ok=True)


@router.get("/fields")
def fields(console: ConsoleDep, key: Annotated[str, Query(max_length=80)]) -> schemas.FieldDetail:
    """A working field of the latest tick, exactly: total, every element and the chosen cell."""
    try:
        parsed = parse_field_key(key)
    except FieldKeyError as error:
        raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, str(error)) from None
    tick = console.loop.latest
    if tick is None:
        raise HTTPException(status.HTTP_503_SERVICE_UNAVAILABLE, "no tick yet; try again")
    try:
        return views.field_detail(tick, parsed)
    except views.NoSuchFieldError as error:
        raise HTTPException(status.HTTP_404_NOT_FOUND, str(error)) from None


@router.get("/params/log")
def params_log(console: ConsoleDep, since: Annotated[int, Query(ge=0)] = 0) -> schemas.ParamsLog:
    """Every parameter change (newest last) after revision ``since``, with its age."""
    loop = console.loop
    now_ns = time.monotonic_ns()
    entries = [
        schemas.ParamLogEntry(
            rev=c.rev,
            t_ns=c.t_ns,
            age_s=round((now_ns - c.t_ns) / 1e9, 3),
            by=c.by,
            changes=c.changes,
        )
        for c in list(loop.params_changed.entries)
        if c.rev > since
    ]
    return schemas.ParamsLog(rev=loop.params_changed.rev, entries=entries)


@router.get("/presets")
def presets(console: ConsoleDep) -> schemas.Presets:
    """The saved presets' names."""
    return schemas.Presets(presets=PresetStore(console.settings.presets).names())


@router.put("/presets/{name}", dependencies=Authorised)
async def save_preset(console: ConsoleDep, name: PresetName) -> schemas.PresetSaved:
    """Save the current parameters (those that differ from the defaults) as ``name``."""
    params = await in_loop(console, lambda: console.loop.params)
    store = PresetStore(console.settings.presets)
    try:
        store.save(name, params)
    except PresetError as error:
        raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, str(error)) from None
    return schemas.PresetSaved(saved=name, params=params.changed(), presets=store.names())


@router.post("/presets/{name}/load", dependencies=Authorised)
async def load_preset(console: ConsoleDep, name: PresetName) -> schemas.ParamsOut:
    """Apply the preset ``name`` (all or nothing; from the next tick)."""
    try:
        params = PresetStore(console.settings.presets).load(name)
    except PresetError as error:
        code = status.HTTP_404_NOT_FOUND if "no preset" in str(error) else 422
        raise HTTPException(code, str(error)) from None
    loop = console.loop

    def apply() -> schemas.ParamsOut:
        loop.update_params(params.changed(), f"preset:{name}", from_defaults=True)
        return views.params(console)

    return await in_loop(console, apply)

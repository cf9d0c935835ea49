"""Health, state, parameters and recordings (DESIGN.md §4)."""

from __future__ import annotations

from fastapi import APIRouter, Body, HTTPException, Request, status

from server.console import schemas, views
from server.console.routes.deps import Authorised, Client, ConsoleDep, get_console, in_loop

router = APIRouter(prefix="/api")


@router.get("/health", tags=["console"])
async def health(request: Request) -> schemas.Health:
    """Loop rate, source, radio link, vision staleness and alarms; ``ok`` when all is well."""
    console = getattr(request.app.state, "console", None)
    if console is None and getattr(request.app.state, "review", False):
        return views.review_health(request.app.state.started_ns)
    return views.health(get_console(request))


# Unset: a plan's ``notes``, which the snapshot form leaves out when there are none.
@router.get("/state", tags=["console"], response_model_exclude_unset=True)
def state(console: ConsoleDep) -> schemas.State:
    """The latest tick: world, plan, per-stage timings (p50/p99), radio and vision health."""
    tick = console.loop.latest
    if tick is None:
        raise HTTPException(status.HTTP_503_SERVICE_UNAVAILABLE, "no tick yet; try again")
    return views.state(console, tick)


@router.get("/params", tags=["params"])
def get_params(console: ConsoleDep) -> schemas.ParamsOut:
    """Every tunable weight: name, group, value, default, min, max, step, unit, help."""
    return views.params(console)


@router.put("/params", tags=["params"], dependencies=Authorised)
async def put_params(
    console: ConsoleDep,
    client: Client,
    update: schemas.ParamsUpdate = Body(...),  # type: ignore[valid-type]  # noqa: B008
) -> schemas.ParamsOut:
    """A partial update ``{name: value}``: all or nothing, applied on the next tick."""
    changes: dict[str, float] = update.model_dump(exclude_unset=True)  # type: ignore[attr-defined]
    return await _update(console, changes, client)


@router.post("/params/reset", tags=["params"], dependencies=Authorised)
async def reset_params(console: ConsoleDep, client: Client) -> schemas.ParamsOut:
    """Every parameter back to its default."""
    by = "reset" if client == "api" else f"{client} reset"
    return await _update(console, {}, by, from_defaults=True)


async def _update(
    console: ConsoleDep, changes: dict[str, float], by: str, *, from_defaults: bool = False
) -> schemas.ParamsOut:
    """The loop's one write path, then the weights as they now are (both in its thread)."""
    loop = console.loop

    def apply() -> schemas.ParamsOut:
        loop.update_params(changes, by, from_defaults=from_defaults)
        return views.params(console)

    return await in_loop(console, apply)

"""Match control (DESIGN.md §4): start, pause, reset, halt, and the simulator's settings."""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated

from fastapi import APIRouter, Body, Path

from server.console import schemas, views
from server.console.routes.deps import Authorised, ConsoleDep, in_loop
from server.console.runtime import Console

router = APIRouter(prefix="/api/match", tags=["match"])


def _then(console: Console, action: Callable[[], None]) -> Callable[[], schemas.ControlOut]:
    """``action``, then the control state it left (both in the loop's thread)."""

    def run() -> schemas.ControlOut:
        action()
        return views.control(console)

    return run


@router.get("")
async def get_match(console: ConsoleDep) -> schemas.ControlOut:
    """Run state, coordination and the simulator's settings."""
    return await in_loop(console, lambda: views.control(console))


@router.post("/start", dependencies=Authorised)
async def start(console: ConsoleDep) -> schemas.ControlOut:
    """Resume after a pause or a halt: plans go to the robots again."""
    loop = console.loop
    return await in_loop(console, _then(console, loop.start))


@router.post("/pause", dependencies=Authorised)
async def pause(console: ConsoleDep) -> schemas.ControlOut:
    """Freeze the simulator (on hardware: hold the robots); ``start`` resumes."""
    loop = console.loop
    return await in_loop(console, _then(console, loop.pause))


@router.post("/reset", dependencies=Authorised)
async def reset(
    console: ConsoleDep, body: Annotated[schemas.ResetIn | None, Body()] = None
) -> schemas.ControlOut:
    """A fresh match from kick-off (simulator), or the planner's and tracker's memory cleared."""
    loop = console.loop
    seed = None if body is None else body.seed
    return await in_loop(console, _then(console, lambda: loop.reset(seed)))


@router.post("/halt", dependencies=Authorised)
async def halt(console: ConsoleDep) -> schemas.ControlOut:
    """Stop every robot now (HALT_ALL on the radio at once); ``start`` resumes."""
    console.loop.halt_now("operator")
    return await in_loop(console, lambda: views.control(console))


@router.put("/settings", dependencies=Authorised)
async def settings(
    console: ConsoleDep, body: Annotated[schemas.MatchSettingsIn, Body()]
) -> schemas.ControlOut:
    """Speed, coordination on/off (paper §4.2), opposition preset; all or nothing."""
    loop = console.loop

    def apply() -> schemas.ControlOut:
        if (body.speed is not None or body.opponents is not None) and loop.sim is None:
            raise LookupError("speed and opponents need the simulator (--source sim)")
        if body.speed is not None:
            loop.set_speed(body.speed)
        if body.opponents is not None:
            loop.set_opponents(body.opponents)
        if body.coordination is not None:
            loop.set_coordination(body.coordination)
        return views.control(console)

    return await in_loop(console, apply)


@router.post("/robots/{robot_id}/failure", dependencies=Authorised)
async def failure(
    console: ConsoleDep,
    robot_id: Annotated[int, Path(ge=0, le=255)],
    body: Annotated[schemas.FailureIn, Body()],
) -> schemas.ControlOut:
    """Inject (or repair) a robot failure in the simulator: it stops obeying and stands still."""
    loop = console.loop
    return await in_loop(console, _then(console, lambda: loop.set_failure(robot_id, body.failed)))

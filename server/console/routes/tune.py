"""Weight tuning from the console: start a tune (token), read its trials as they finish, stop it.

The run is ``maps-console tune`` on this machine's process pool (server/tune/service.py); its best
weights become a preset the dashboard lists and loads (docs/scaling.md).
"""

from __future__ import annotations

import os
from typing import Any

from fastapi import APIRouter, HTTPException, Request, status

from server.console import schemas
from server.console.routes.deps import Authorised
from server.tune.search import TuneConfig
from server.tune.service import TuneBusyError, TuneService
from server.tune.space import SpaceError, parse_space

router = APIRouter(prefix="/api", tags=["tune"])


def _service(request: Request) -> TuneService:
    service: TuneService = request.app.state.tune
    return service


@router.get("/tune", response_model=schemas.TuneStatus)
def tune_status(request: Request) -> dict[str, Any]:
    """The current or last tune: its state, the trials finished so far, the best and preset."""
    return _service(request).status()


@router.post(
    "/tune",
    dependencies=Authorised,
    status_code=status.HTTP_202_ACCEPTED,
    response_model=schemas.TuneStatus,
)
def tune_start(request: Request, body: schemas.TuneIn) -> dict[str, Any]:
    """Start a tune on this machine's cores; 409 while another runs, 422 on a bad search space."""
    try:
        dims = parse_space(body.params)
    except SpaceError as error:
        raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, f"params: {error}") from None
    workers = body.workers or os.cpu_count() or 1
    config = TuneConfig(
        dims=dims,
        budget=body.budget,
        sessions_per_trial=body.sessions_per_trial,
        minutes=body.minutes,
        opponents=tuple(body.opponents),
        objective=body.objective,
        profile=body.profile,
        sampler=body.sampler,
        seed=body.seed,
        holdout=body.holdout,
        top=body.top,
        window=body.window or max(4, workers),  # as the command line's default
    )
    try:
        return _service(request).start(config, workers, body.preset)
    except TuneBusyError as error:
        raise HTTPException(status.HTTP_409_CONFLICT, str(error)) from None


@router.post("/tune/stop", dependencies=Authorised, response_model=schemas.TuneStatus)
def tune_stop(request: Request) -> dict[str, Any]:
    """Stop the running tune now; the trials that finished stay in its journal."""
    return _service(request).stop()

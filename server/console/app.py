"""The console's FastAPI app, built by a factory whose lifespan starts and stops the match loop.

Nothing is created at import time: the loop, the devices and the recorder exist only between
start-up and shutdown, and shutdown halts the robots before anything else.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.middleware.trustedhost import TrustedHostMiddleware

from server import __version__
from server.console.guards import CALIBRATION_BODY_BYTES, TokenFirst, trusted_hosts
from server.console.presets import PresetStore
from server.console.routes import ROUTERS, calibration
from server.console.runtime import Console, build_console
from server.console.settings import ConsoleSettings
from server.console.viser_view import ViserView
from server.recording.library import Library
from server.recording.whatif_pool import default_workers
from server.tune.service import TuneService

Builder = Callable[[ConsoleSettings], Console]


def create_app(
    settings: ConsoleSettings, *, build: Builder = build_console, review: Library | None = None
) -> FastAPI:
    """The app for ``settings`` (which must carry a token: see ``ConsoleSettings.with_token``).

    With ``review``, the app serves those recordings only: no loop, no devices, no 3D view.
    """
    if not settings.token:
        raise ValueError("the console needs a token (ConsoleSettings.with_token())")

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        if review is not None:
            app.state.library = review
            try:
                yield
            finally:
                review.close()
            return
        console = await asyncio.to_thread(build, settings)
        library = Library(
            settings.record,
            current=lambda: console.recorder,
            whatif_workers=default_workers(live=True),  # a core left to the match loop
        )
        app.state.library = library
        console.hub.attach(asyncio.get_running_loop())
        console.loop.start_thread()
        app.state.console = console
        viser = None
        if settings.viser_port >= 0:
            viser = await asyncio.to_thread(ViserView, console, settings.viser_port)
        app.state.viser = viser
        try:
            yield
        finally:
            app.state.console = None
            app.state.viser = None
            await asyncio.to_thread(console.close)
            library.close()
            if viser is not None:
                await asyncio.to_thread(viser.close)
            await asyncio.to_thread(app.state.tune.close)  # a running tune's workers end too

    app = FastAPI(
        title="MAPS Console",
        version=__version__,
        description="The live match console: loop health and state, the planner's parameters, "
        "match control. Routes that change the match need `Authorization: Bearer <token>`.",
        lifespan=lifespan,
        max_body_size=settings.max_body_bytes,
    )
    app.state.token = settings.token
    app.state.allowed_origins = settings.allowed_origins
    app.state.review = review is not None
    app.state.started_ns = time.monotonic_ns()
    app.state.library = None
    app.state.console = None
    app.state.viser = None
    app.state.tune = TuneService(PresetStore(settings.presets), settings.tuning)
    app.add_exception_handler(RequestValidationError, _validation_error)
    app.add_middleware(TokenFirst, token=settings.token)
    # Added last, so it runs first: a request for a foreign host name gets nothing else.
    app.add_middleware(
        TrustedHostMiddleware, allowed_hosts=trusted_hosts(settings.host, settings.allowed_hosts)
    )
    calibration_bytes = max(settings.max_body_bytes, CALIBRATION_BODY_BYTES)
    for router in ROUTERS:
        large = router is calibration.router  # the page posts sampled colours and whole files
        app.include_router(router, max_body_size=calibration_bytes if large else None)
    return app


async def _validation_error(request: Request, error: Exception) -> JSONResponse:
    """FastAPI's 422 body, with a first line naming the field (``update.foo: ...``)."""
    assert isinstance(error, RequestValidationError)
    errors = error.errors()
    first = errors[0] if errors else {}
    loc = [str(p) for p in first.get("loc", ()) if p != "body"]
    message = f"{'.'.join(loc) or 'body'}: {first.get('msg', 'invalid')}"
    if first.get("type") == "json_invalid":
        reason = first.get("ctx", {}).get("error", "invalid JSON")
        message = f"body: malformed JSON at character {'.'.join(loc) or '0'}: {reason}"
    # Only type, loc and msg: the rejected input may be NaN or huge, which JSON cannot carry.
    detail = [
        {"type": e.get("type"), "loc": list(e.get("loc", ())), "msg": e.get("msg")} for e in errors
    ]
    return JSONResponse(
        status_code=422, content={"detail": jsonable_encoder(detail), "message": message}
    )

"""Shared route helpers: the console of this app, and running a request in the loop's thread."""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from typing import Annotated, Any, Literal, TypeVar

from fastapi import Depends, HTTPException, Request, status

from server.console.runtime import Console
from server.console.security import require_token

T = TypeVar("T")
LOOP_ANSWER_S = 3.0


def get_console(request: Request) -> Console:
    console: Console | None = getattr(request.app.state, "console", None)
    if console is None:
        raise HTTPException(status.HTTP_503_SERVICE_UNAVAILABLE, "the console is not running")
    return console


ConsoleDep = Annotated[Console, Depends(get_console)]
Authorised = [Depends(require_token)]

ClientName = Literal["api", "dashboard"]
CLIENT_HEADER = "X-Maps-Client"
_CLIENTS: dict[str, ClientName] = {"api": "api", "dashboard": "dashboard"}


def client_name(request: Request) -> ClientName:
    """Who a change is by, as the change log records it: the dashboard says so in the
    ``X-Maps-Client`` header; a bare API call is ``api``. Any other value is a 422 naming the
    header. (Read from the request, not declared: the header is not an input of the route.)"""
    given = request.headers.get(CLIENT_HEADER)
    if given is None:
        return "api"
    client = _CLIENTS.get(given.strip().lower())
    if client is None:
        raise HTTPException(
            status.HTTP_422_UNPROCESSABLE_CONTENT,
            f"{CLIENT_HEADER}: {given[:40]!r} is not a client (api or dashboard)",
        )
    return client


Client = Annotated[ClientName, Depends(client_name)]


async def in_loop(console: Console, fn: Callable[[], T]) -> T:
    """``fn`` run at the start of the loop's next tick; its errors as HTTP errors."""
    future = console.loop.call(fn)
    try:
        result: Any = await asyncio.wait_for(asyncio.wrap_future(future), LOOP_ANSWER_S)
    except TimeoutError:
        future.cancel()
        raise HTTPException(
            status.HTTP_503_SERVICE_UNAVAILABLE, "the match loop did not answer in time"
        ) from None
    except LookupError as error:  # needs the simulator
        raise HTTPException(status.HTTP_409_CONFLICT, str(error)) from None
    except ValueError as error:
        raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, str(error)) from None
    return result  # type: ignore[no-any-return]

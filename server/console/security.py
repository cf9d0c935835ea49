"""Who may change the match: a bearer token for every route that changes it, and an Origin
check on WebSockets (Starlette's CORS middleware does not cover them); viewing needs neither."""

from __future__ import annotations

import secrets
from typing import Annotated
from urllib.parse import urlsplit

from fastapi import Depends, HTTPException, Request, WebSocket, status
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

LOOPBACK_HOSTS = frozenset({"127.0.0.1", "localhost", "::1"})

bearer = HTTPBearer(
    auto_error=False,
    description="The console's token (--token, MAPS_CONSOLE_TOKEN, or printed at start-up)",
)


def token_matches(expected: str, given: str | None) -> bool:
    return given is not None and secrets.compare_digest(expected.encode(), given.encode())


def require_token(
    request: Request,
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(bearer)],
) -> None:
    """A dependency: 401 unless ``Authorization: Bearer <token>`` carries the console's token."""
    expected: str = request.app.state.token
    given = credentials.credentials if credentials is not None else None
    if not token_matches(expected, given):
        raise HTTPException(
            status.HTTP_401_UNAUTHORIZED,
            detail="this changes the match: send Authorization: Bearer <token>",
            headers={"WWW-Authenticate": "Bearer"},
        )


def origin_allowed(websocket: WebSocket, extra: tuple[str, ...]) -> bool:
    """Whether a WebSocket's Origin may connect (``origin_ok`` on this server's own port)."""
    server = websocket.scope.get("server")
    own_port = server[1] if server else None
    return origin_ok(websocket.headers.get("origin"), own_port, extra)


def origin_ok(origin: str | None, own_port: int | None, extra: tuple[str, ...]) -> bool:
    """The Origin rule of every WebSocket the console serves (``/ws/live``, the 3D view).

    No Origin: not a browser (a script), allowed. A browser's Origin must be the server's own
    page (a loopback host on the port it listens on) or one listed in ``extra``. The Host header
    is not trusted for this, so a DNS-rebinding page cannot pass.
    """
    if origin is None:
        return True
    if origin in extra:
        return True
    try:
        parts = urlsplit(origin)
        port = parts.port
    except ValueError:
        return False
    if parts.scheme not in ("http", "https") or parts.hostname not in LOOPBACK_HOSTS:
        return False
    default = 443 if parts.scheme == "https" else 80
    return (port if port is not None else default) == own_port

"""What every request passes before any route sees it:

1. the Host header names this console (loopback, the bound address or a configured name), so a
   DNS-rebinding page cannot read the state or the camera, on HTTP and WebSockets alike
   (Starlette's TrustedHostMiddleware with ``trusted_hosts``);
2. on a route that changes the match, the token, before a byte of the body is read
   (``TokenFirst``; FastAPI reads and parses a body before it runs a route's dependencies);
3. the body's size, from ``Content-Length`` and counted as it streams in (FastAPI's
   ``max_body_size``, set by the app factory: ``DEFAULT_MAX_BODY_BYTES``, more for calibration).
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from typing import Any

from starlette.routing import Match
from starlette.types import ASGIApp, Receive, Scope, Send

from server.console.security import LOOPBACK_HOSTS, require_token, token_matches

KIB = 1024
DEFAULT_MAX_BODY_BYTES = 64 * KIB
"""JSON bodies of the API (a parameter update, match control) are a few hundred bytes."""
CALIBRATION_BODY_BYTES = 1024 * KIB
"""The calibration page posts up to 20,000 sampled colours (~300 KB) or a whole calibration."""
WILDCARD_HOSTS = frozenset({"0.0.0.0", "::", "[::]", ""})


def trusted_hosts(bound: str, extra: Iterable[str]) -> list[str]:
    """Host names for TrustedHostMiddleware: loopback, the address the console is bound to
    (unless it is a wildcard) and the configured names; IPv6 literals in brackets."""
    names = {*LOOPBACK_HOSTS, *extra}
    if bound not in WILDCARD_HOSTS:
        names.add(bound)
    return sorted(f"[{n.strip('[]')}]" if ":" in n else n.lower() for n in names)


class TokenFirst:
    """401 for a guarded route without the token, before its body is read (pure ASGI)."""

    def __init__(self, app: ASGIApp, *, token: str) -> None:
        self.app = app
        self.token = token

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if (
            scope["type"] == "http"
            and not token_matches(self.token, _bearer(scope))
            and _guarded(scope.get("app"), scope)
        ):
            await _unauthorised(send)
            return
        await self.app(scope, receive, send)


def _guarded(router: Any, scope: Scope) -> bool:
    """Whether the route ``scope`` goes to needs the token (its dependencies say so)."""
    for route in getattr(router, "routes", ()):
        inner = getattr(route, "original_router", None)  # FastAPI's included routers
        if inner is not None:
            if _guarded(inner, scope):
                return True
            continue
        match, _ = route.matches(scope)
        if match is Match.FULL:
            return any(d.dependency is require_token for d in getattr(route, "dependencies", ()))
    return False


def _bearer(scope: Scope) -> str | None:
    for key, value in scope["headers"]:
        if key == b"authorization":
            scheme, _, credentials = value.decode("latin-1").partition(" ")
            return credentials.strip() if scheme.lower() == "bearer" else None
    return None


async def _unauthorised(send: Send) -> None:
    """The same 401 as ``require_token``'s."""
    body = json.dumps({"detail": "this changes the match: send Authorization: Bearer <token>"})
    headers = [
        (b"content-type", b"application/json"),
        (b"content-length", b"%d" % len(body)),
        (b"www-authenticate", b"Bearer"),
    ]
    await send({"type": "http.response.start", "status": 401, "headers": headers})
    await send({"type": "http.response.body", "body": body.encode()})

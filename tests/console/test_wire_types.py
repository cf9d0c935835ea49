"""One wire contract: every route answers with a model of ``server.console.schemas``, and the
dashboard's TypeScript types (web/src/wire.gen.ts) are exactly what those models generate."""

from __future__ import annotations

import pytest
from fastapi.responses import JSONResponse
from fastapi.routing import APIRoute
from pydantic import BaseModel

from server.console import schemas, typegen
from server.console.app import create_app
from server.console.routes import ROUTERS
from server.console.settings import ConsoleSettings
from tests.console.servers import TOKEN

NOT_JSON = {("GET", "/api/calibration/frame"), ("GET", "/api/recordings/{name}/series.csv")}
"""Routes that answer with something other than JSON (a camera image, a CSV)."""


def _routes() -> list[APIRoute]:
    return [r for router in ROUTERS for r in router.routes if isinstance(r, APIRoute)]


def test_the_app_serves_exactly_the_routers_the_contract_walks() -> None:
    app = create_app(ConsoleSettings(token=TOKEN, viser_port=-1))
    served = {(m.upper(), path) for path, ops in app.openapi()["paths"].items() for m in ops}
    walked = {(m, r.path) for r in _routes() if r.include_in_schema for m in r.methods}
    assert served == walked


def test_every_json_route_has_a_response_model_from_the_schemas_module() -> None:
    missing = []
    for route in _routes():
        if not route.include_in_schema:
            continue  # the dashboard's pages and files
        for method in route.methods:
            if (method, route.path) in NOT_JSON:
                assert route.response_model is None
                assert not issubclass(route.response_class, JSONResponse)  # type: ignore[arg-type]
                continue
            model = route.response_model
            if not (isinstance(model, type) and issubclass(model, BaseModel)):
                missing.append(f"{method} {route.path}")
            elif model.__module__ != schemas.__name__:
                missing.append(f"{method} {route.path}: {model.__name__} is outside schemas")
    assert missing == []


def test_every_request_body_is_a_schemas_model() -> None:
    bodies = [m for r in _routes() for m in typegen.route_models(r) if m is not r.response_model]
    assert {m.__name__ for m in bodies} >= {"ParamsUpdate", "MatchSettingsIn", "SamplesIn"}
    assert all(m.__module__ == schemas.__name__ for m in bodies)


def test_the_committed_typescript_types_are_what_the_models_generate() -> None:
    generated = typegen.typescript()
    committed = typegen.OUTPUT.read_text(encoding="utf-8")
    assert generated == committed, "web/src/wire.gen.ts is out of date: run make types"
    # What the hand-written types used to miss.
    for name in ("frame_format: string;", "key: string;", "subscribe: Subscribe;"):
        assert name in committed


def test_a_changed_model_changes_the_typescript(monkeypatch: pytest.MonkeyPatch) -> None:
    """The drift check above can fail: a new message shows up in the generated types."""

    class Replayed(BaseModel):
        recording: str

    monkeypatch.setattr(schemas, "WIRE_MODELS", (*schemas.WIRE_MODELS, Replayed))
    generated = typegen.typescript()
    assert "export interface Replayed {" in generated
    assert generated != typegen.OUTPUT.read_text(encoding="utf-8")

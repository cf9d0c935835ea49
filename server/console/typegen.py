"""The dashboard's TypeScript types, generated from the wire contract (``server.console.schemas``).

Every model a route answers with or takes, and every stream message, goes into one JSON Schema;
json-schema-to-typescript (pinned in web/package-lock.json) turns it into web/src/wire.gen.ts.
``make run`` and ``make test`` regenerate it; tests/console/test_wire_types.py fails when the
committed file and the models drift. Run ``python -m server.console.typegen [--check]``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path
from typing import Any, get_args

from fastapi.routing import APIRoute
from pydantic import BaseModel
from pydantic.json_schema import models_json_schema

from server.console import schemas
from server.console.routes import ROUTERS

WEB_DIR = Path(__file__).resolve().parents[2] / "web"
OUTPUT = WEB_DIR / "src" / "wire.gen.ts"
JSON2TS = WEB_DIR / "node_modules" / ".bin" / "json2ts"
BANNER = (
    "// Generated from server/console/schemas.py by `python -m server.console.typegen`"
    " (make run / make test): do not edit."
)


def route_models(route: APIRoute) -> list[type[BaseModel]]:
    """The models a route takes (its body) and answers with."""
    annotations = [route.response_model]
    if route.body_field is not None:
        body = route.body_field.field_info.annotation
        annotations += [body, *get_args(body)]  # a body may be ``Model | None``
    return [a for a in annotations if isinstance(a, type) and issubclass(a, BaseModel)]


def contract_models() -> list[type[BaseModel]]:
    """Every route's models and the stream's messages, by name (in a stable order)."""
    found: dict[str, type[BaseModel]] = {}
    for router in ROUTERS:
        for route in router.routes:
            if isinstance(route, APIRoute):
                for model in route_models(route):
                    found.setdefault(model.__name__, model)
    for model in schemas.WIRE_MODELS:
        found.setdefault(model.__name__, model)
    return [found[name] for name in sorted(found)]


def _tidy(node: Any, *, keep_title: bool = False) -> Any:
    """The schema as json-schema-to-typescript reads it best: no per-property titles (they would
    become one alias type each) and tuples in draft-07 form (it does not read ``prefixItems``)."""
    if isinstance(node, list):
        return [_tidy(item) for item in node]
    if not isinstance(node, dict):
        return node
    out = {}
    for key, value in node.items():
        if key == "title" and not keep_title:
            continue
        if key == "prefixItems":
            out["items"] = _tidy(value)
        elif key in ("$defs", "properties"):
            out[key] = {name: _tidy(sub, keep_title=key == "$defs") for name, sub in value.items()}
        else:
            out[key] = _tidy(value)
    return out


def json_schema() -> dict[str, Any]:
    models = contract_models()
    _, top = models_json_schema(
        [(m, "serialization") for m in models], ref_template="#/$defs/{model}"
    )
    names = [m.__name__ for m in models]
    return {
        "title": "Wire",
        "description": "Every message of the console's HTTP and WebSocket contract, by name.",
        "type": "object",
        "properties": {name: {"$ref": f"#/$defs/{name}"} for name in names},
        "required": names,
        "additionalProperties": False,
        "$defs": _tidy(top["$defs"]),
    }


def typescript() -> str:
    """The generated TypeScript (needs web/node_modules: ``cd web && npm ci``)."""
    if not JSON2TS.exists():
        raise FileNotFoundError(
            f"{JSON2TS.relative_to(WEB_DIR.parent)} is missing: cd web && npm ci"
        )
    result = subprocess.run(
        [
            str(JSON2TS),
            "--unreachableDefinitions",
            "--unknownAny",
            "--additionalProperties=false",
            f"--bannerComment={BANNER}",
        ],
        input=json.dumps(json_schema()),
        capture_output=True,
        text=True,
        check=True,
        cwd=WEB_DIR,
    )
    return result.stdout


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the file is out of date")
    args = parser.parse_args(argv)
    text = typescript()
    current = OUTPUT.read_text(encoding="utf-8") if OUTPUT.exists() else ""
    if args.check:
        if current != text:
            print(f"{OUTPUT.name} is out of date: run make types", file=sys.stderr)
            return 1
        return 0
    if current != text:
        OUTPUT.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())

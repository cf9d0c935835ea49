"""The dashboard's pages and files (web/): ``/``, ``/calibrate``, ``/tune``, ``/docs`` (Swagger UI),
the compiled scripts in web/dist and the few packages they use from web/node_modules (no CDN: the
pages work offline at a venue)."""

from __future__ import annotations

from pathlib import Path

from fastapi import APIRouter, HTTPException, status
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import FileResponse, HTMLResponse

router = APIRouter(include_in_schema=False)
WEB_DIR = Path(__file__).resolve().parents[3] / "web"
TYPES = {
    ".html": "text/html",
    ".js": "text/javascript",
    ".css": "text/css",
    ".mjs": "text/javascript",
    ".map": "application/json",
    ".svg": "image/svg+xml",
    ".png": "image/png",
}
SERVED_DIRS = (
    "dist",
    "node_modules/d3-array/dist",
    "node_modules/d3-contour/dist",
    "node_modules/internmap/src",
    "node_modules/d3-scale-chromatic/src",
    "node_modules/dockview-core/dist",
    "node_modules/swagger-ui-dist",
)
"""Folders under web/ whose files (of the types above) are served, and nothing else."""


@router.get("/")
def index() -> FileResponse:
    return _file(WEB_DIR / "index.html")


@router.get("/calibrate")
def calibrate() -> FileResponse:
    return _file(WEB_DIR / "calibrate.html")


@router.get("/docs")
def docs() -> HTMLResponse:
    """Swagger UI from the page's own copy of swagger-ui-dist (FastAPI's default is a CDN)."""
    assets = "/web/node_modules/swagger-ui-dist"
    return get_swagger_ui_html(
        openapi_url="/openapi.json",
        title="MAPS Console API",
        swagger_js_url=f"{assets}/swagger-ui-bundle.js",
        swagger_css_url=f"{assets}/swagger-ui.css",
        swagger_favicon_url=f"{assets}/favicon-32x32.png",
    )


@router.get("/tune")
def tune() -> FileResponse:
    return _file(WEB_DIR / "tune.html")


@router.get("/web/{name:path}")
def web_file(name: str) -> FileResponse:
    path = (WEB_DIR / name).resolve()
    allowed = path.parent == WEB_DIR or any(
        path.is_relative_to(WEB_DIR / folder) for folder in SERVED_DIRS
    )
    if not allowed or path.suffix not in TYPES or not path.is_file():
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"no file {name!r}")
    return _file(path)


def _file(path: Path) -> FileResponse:
    if not path.is_file():
        raise HTTPException(
            status.HTTP_404_NOT_FOUND, f"web/{path.name} is missing from this install"
        )
    return FileResponse(path, media_type=TYPES[path.suffix], headers={"Cache-Control": "no-cache"})

"""The dashboard's pages and files (web/): ``/``, ``/calibrate``, ``/tune``, the compiled scripts in
web/dist and the few ES modules it imports from web/node_modules (no CDN: it works offline)."""

from __future__ import annotations

from pathlib import Path

from fastapi import APIRouter, HTTPException, status
from fastapi.responses import FileResponse

router = APIRouter(include_in_schema=False)
WEB_DIR = Path(__file__).resolve().parents[3] / "web"
TYPES = {
    ".html": "text/html",
    ".js": "text/javascript",
    ".css": "text/css",
    ".mjs": "text/javascript",
    ".map": "application/json",
    ".svg": "image/svg+xml",
}
SERVED_DIRS = (
    "dist",
    "node_modules/d3-array/dist",
    "node_modules/d3-contour/dist",
    "node_modules/internmap/src",
)
"""Folders under web/ whose files (of the types above) are served, and nothing else."""


@router.get("/")
def index() -> FileResponse:
    return _file(WEB_DIR / "index.html")


@router.get("/calibrate")
def calibrate() -> FileResponse:
    return _file(WEB_DIR / "calibrate.html")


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

"""The page at ``/`` and its files (web/): the minimal live view until the dashboard lands."""

from __future__ import annotations

from pathlib import Path

from fastapi import APIRouter, HTTPException, status
from fastapi.responses import FileResponse

router = APIRouter(include_in_schema=False)
WEB_DIR = Path(__file__).resolve().parents[3] / "web"
WEB_FILES = {"index.html": "text/html", "live.js": "text/javascript", "live.css": "text/css"}


@router.get("/")
def index() -> FileResponse:
    return _file("index.html")


@router.get("/web/{name}")
def web_file(name: str) -> FileResponse:
    if name not in WEB_FILES:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"no file {name!r}")
    return _file(name)


def _file(name: str) -> FileResponse:
    path = WEB_DIR / name
    if not path.is_file():
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"web/{name} is missing from this install")
    return FileResponse(path, media_type=WEB_FILES[name], headers={"Cache-Control": "no-cache"})

"""Thin FastAPI routers over the match loop (DESIGN.md §4)."""

from __future__ import annotations

from fastapi import APIRouter

from server.console.routes import api, calibration, dashboard, live, match, pages, recordings, tune

ROUTERS: tuple[APIRouter, ...] = (
    api.router,
    dashboard.router,
    match.router,
    calibration.router,
    live.router,
    recordings.router,
    tune.router,
    pages.router,
)
"""Every router of the app, in the order it includes them (the wire types are built from these)."""

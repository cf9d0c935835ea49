"""Thin FastAPI routers over the match loop (DESIGN.md §4)."""

"""``maps-console replay [DIR|FILE.mcap]``: the dashboard in review mode (DESIGN.md §3).

Recordings only: no match loop, no radio, no simulator, no 3D view. The token guards bookmarks
as in ``serve``; everything else is viewing.
"""

from __future__ import annotations

import argparse
import signal
from pathlib import Path

import uvicorn

from server.commands.serve import bind, server_config
from server.console.app import create_app
from server.console.settings import load_settings
from server.errors import UserError
from server.recording.library import NAME, Library


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "path", nargs="?", default="recordings", help="a recordings folder or one .mcap file"
    )
    parser.add_argument("--host", default=None, help="address to bind (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=None, help="port (default 8000; 0: any)")
    parser.add_argument("--token", default=None, help="the token for bookmarks (default: random)")


def library_for(path: Path) -> Library:
    if path.is_dir():
        return Library(path)
    if path.is_file():
        if not NAME.match(path.name):
            raise UserError(f"{path}: not a recording (expected a .mcap file)")
        return Library(path.parent, only=path.name)
    raise UserError(f"{path}: no such file or folder")


def run(args: argparse.Namespace) -> int:
    library = library_for(Path(args.path))
    settings = load_settings(
        host=args.host, port=args.port, token=args.token, record=None, viser_port=-1
    ).with_token()
    sock = bind(settings)
    app = create_app(settings, review=library)
    server = uvicorn.Server(server_config(app))
    port = sock.getsockname()[1]
    print(f"MAPS Console (review): {settings.dashboard_url(port)}", flush=True)
    print(f"  recordings from {args.path}", flush=True)
    previous = signal.signal(signal.SIGTERM, lambda *_: None)
    try:
        server.run(sockets=[sock])
    finally:
        signal.signal(signal.SIGTERM, previous)
        sock.close()
    return 0

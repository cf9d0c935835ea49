"""``maps-console vision``: the vision pipeline on recorded frames (DESIGN.md §3).

Prints one line per frame: with ``--json`` a world snapshot plus ``frame`` and ``t_ns`` (home
robots carry the ids kept by tracking from ``--initial``; every object also carries its
velocity and ``age_ns``), otherwise a short text summary. A frame that cannot be used is
reported on stderr and skipped; the run fails only when no frame could be used at all.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from server.errors import UserError
from server.snapshot import load_initial, world_to_dict
from server.vision.calibration import load_calibration
from server.vision.pipeline import VisionPipeline, VisionResult
from server.vision.sources import FolderSource, FrameSource, VideoSource

DEFAULT_FPS = 60.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--frames", metavar="DIR", help="a folder of images, read in name order")
    source.add_argument("--video", metavar="PATH", help="a video file OpenCV can read")
    parser.add_argument(
        "--calibration", required=True, metavar="FILE.json", help="the camera's calibration"
    )
    parser.add_argument(
        "--initial",
        metavar="FILE.json",
        help="a world snapshot whose home robots give each id, role and start pose",
    )
    parser.add_argument("--json", action="store_true", help="print JSON lines")
    parser.add_argument(
        "--fps",
        type=float,
        default=None,
        help=f"frame rate for timestamps (folders: default {DEFAULT_FPS:g}; "
        "videos: default the file's own timestamps)",
    )


def _fps(value: float | None) -> float | None:
    if value is not None and not (math.isfinite(value) and value > 0):
        raise UserError(f"--fps must be a positive number, got {value}")
    return value


def snapshot_line(result: VisionResult, frame: int) -> dict[str, Any]:
    """The JSON line of one frame: the world snapshot, velocities and ages, frame and t_ns."""
    world = result.world
    out: dict[str, Any] = {"frame": frame, "t_ns": result.t_ns, **world_to_dict(world)}
    out["field"] = {k: out["field"][k] for k in ("length_m", "width_m", "goal_width_m")}
    if world.ball is not None:
        b = world.ball
        out["ball"] = _rounded(b.x_m, b.y_m, b.vx_mps, b.vy_mps, b.age_ns)
    out["home"] = [
        {"id": r.id, **_rounded(r.x_m, r.y_m, r.vx_mps, r.vy_mps, r.age_ns)}
        | {"theta": round(r.theta_rad, 4), "role": r.role.value}
        for r in world.home
    ]
    out["opponents"] = [
        _rounded(o.x_m, o.y_m, o.vx_mps, o.vy_mps, o.age_ns) for o in world.opponents
    ]
    return out


def _rounded(x: float, y: float, vx: float, vy: float, age_ns: int) -> dict[str, Any]:
    return {
        "x": round(x, 4),
        "y": round(y, 4),
        "vx": round(vx, 3),
        "vy": round(vy, 3),
        "age_ns": age_ns,
    }


def _text_line(result: VisionResult, frame: int) -> str:
    w = result.world
    ball = "-" if w.ball is None else f"({w.ball.x_m:+.3f}, {w.ball.y_m:+.3f})"
    home = " ".join(
        f"{r.id}:({r.x_m:+.3f}, {r.y_m:+.3f}, {math.degrees(r.theta_rad):+.0f}deg)" for r in w.home
    )
    return (
        f"frame {frame} t={result.t_ns / 1e6:.1f}ms ball {ball} home {home or '-'} "
        f"opponents {len(w.opponents)} ({result.detect_us:.0f}us)"
    )


def run(args: argparse.Namespace) -> int:
    calibration = load_calibration(args.calibration)
    initial = load_initial(args.initial) if args.initial else None
    fps = _fps(args.fps)
    source: FrameSource
    if args.frames is not None:
        source = FolderSource(args.frames, fps=DEFAULT_FPS if fps is None else fps)
    else:
        source = VideoSource(args.video, fps=fps)
    pipeline = VisionPipeline(calibration, initial=initial)
    used = skipped = 0
    try:
        while (captured := source.read()) is not None:
            where = f"frame {captured.seq}" + (f" ({captured.name})" if captured.name else "")
            error = captured.error
            result = None
            if error is None:
                result = pipeline.process(captured.image, captured.t_ns)
                error = result.error
            if error is not None or result is None:
                skipped += 1
                print(f"maps-console: {where}: {error}; skipped", file=sys.stderr)
                continue
            used += 1
            if args.json:
                print(json.dumps(snapshot_line(result, captured.seq)))
            else:
                print(_text_line(result, captured.seq))
    finally:
        source.close()
    if used == 0:
        raise UserError(f"no usable frame ({skipped} skipped)")
    if skipped:
        print(f"maps-console: {skipped} of {used + skipped} frames skipped", file=sys.stderr)
    return 0

"""Frame sources on real files: a folder with a bad image in it, a video file."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from server.errors import UserError
from server.sim.camera import CameraSpec, SimCamera
from server.vision.sources import FolderSource, VideoSource
from tests.vision.scenes import truth

SMALL = SimCamera(CameraSpec(width_px=160, height_px=120))


def test_folder_frames_come_in_name_order_timed_at_fps_with_bad_files_reported(
    tmp_path: Path,
) -> None:
    rng = np.random.default_rng(0)
    for name in ("b.png", "a.png", "d.png"):
        cv2.imwrite(str(tmp_path / name), SMALL.render(truth(0.0), rng))
    (tmp_path / "c.png").write_bytes(b"not a png")
    cv2.imwrite(str(tmp_path / "e.png"), np.zeros((120, 160), np.uint8))  # greyscale
    (tmp_path / "notes.txt").write_text("ignored")
    source = FolderSource(tmp_path, fps=50)
    frames = []
    while (frame := source.read()) is not None:
        frames.append(frame)
    assert [f.name for f in frames] == ["a.png", "b.png", "c.png", "d.png", "e.png"]
    assert [f.t_ns for f in frames] == [0, 20_000_000, 40_000_000, 60_000_000, 80_000_000]
    assert [f.error is None for f in frames] == [True, True, False, True, False]
    assert "cannot decode c.png" in (frames[2].error or "")
    assert "greyscale" in (frames[4].error or "")
    assert frames[0].image is not None and frames[0].image.shape == (120, 160, 3)


def test_missing_or_empty_folders_are_user_errors(tmp_path: Path) -> None:
    with pytest.raises(UserError, match="no such folder"):
        FolderSource(tmp_path / "nope")
    with pytest.raises(UserError, match="no images"):
        FolderSource(tmp_path)


def test_video_file_frames_with_their_own_timestamps(tmp_path: Path) -> None:
    path = tmp_path / "clip.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 25, (160, 120))
    rng = np.random.default_rng(1)
    for i in range(6):
        writer.write(SMALL.render(truth(i / 25), rng))
    writer.release()
    source = VideoSource(str(path))
    frames = []
    while (frame := source.read()) is not None:
        frames.append(frame)
    source.close()
    assert [f.seq for f in frames] == list(range(6))
    assert [round(f.t_ns / 1e6) for f in frames] == [0, 40, 80, 120, 160, 200]
    assert all(f.image is not None and f.image.shape == (120, 160, 3) for f in frames)


def test_unopenable_videos_are_user_errors(tmp_path: Path) -> None:
    with pytest.raises(UserError, match="no such file"):
        VideoSource(str(tmp_path / "missing.avi"))
    junk = tmp_path / "junk.avi"
    junk.write_bytes(b"\x00" * 100)
    with pytest.raises(UserError, match="cannot open"):
        VideoSource(str(junk))

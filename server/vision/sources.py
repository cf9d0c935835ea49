"""Frame sources behind one small interface: cameras, video files and streams (OpenCV
VideoCapture) and folders of images (the simulator's camera is ``server.console.sim_source``).

Each ``read()`` gives the next frame with its sequence number and capture time, or None when a
finite source has ended. A frame that could not be had (an unreadable image, a stalled camera)
comes back as a CapturedFrame with ``error`` set and no image: reported, never raised, so the
loop carries on. Only opening a source that cannot exist (no such folder or file) raises.
"""

from __future__ import annotations

import io
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import cv2
import numpy as np
import numpy.typing as npt
from PIL import Image, UnidentifiedImageError

from server.errors import UserError
from server.textfile import TextFileError, read_regular_file

MAX_IMAGE_SIDE = 4096
MAX_IMAGE_PIXELS = MAX_IMAGE_SIDE * MAX_IMAGE_SIDE
"""A 4K camera gives 8.3 million pixels; 16.8 million is twice that, 50 MB decoded."""
MAX_IMAGE_FILE_BYTES = 64 * 1024 * 1024
IMAGE_SUFFIXES = frozenset({".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".webp"})
REOPEN_AFTER_FAILURES = 30


@dataclass(frozen=True, slots=True)
class CapturedFrame:
    seq: int
    t_ns: int
    image: npt.NDArray[np.uint8] | None
    error: str | None = None
    name: str = ""
    """Where the frame came from (a file name, "camera 0"), for messages."""


class FrameSource(Protocol):
    def read(self) -> CapturedFrame | None: ...
    def close(self) -> None: ...


def read_image(path: Path) -> tuple[npt.NDArray[np.uint8] | None, str | None]:
    """An 8-bit BGR image from a file, or the reason it cannot be one.

    The file must be a regular file of at most ``MAX_IMAGE_FILE_BYTES`` whose header (read by
    Pillow, which does not decode) gives at most ``MAX_IMAGE_PIXELS``: a small PNG can claim
    30000x30000 pixels, 2.7 GB decoded.
    """
    data, error = _bounded_image_file(path)
    if data is None:
        return None, error
    image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if image is None:
        return None, f"cannot decode {path.name} as an image"
    if image.dtype != np.uint8:
        return None, f"{path.name} is {image.dtype} per channel; vision needs 8-bit colour"
    if image.ndim == 2 or image.shape[2] == 1:
        return None, f"{path.name} is greyscale; vision needs a colour (BGR) image"
    if image.shape[2] == 4:
        image = cv2.cvtColor(image, cv2.COLOR_BGRA2BGR)
    return np.asarray(image, dtype=np.uint8), None


def _bounded_image_file(path: Path) -> tuple[bytes | None, str | None]:
    try:
        data = read_regular_file(path, MAX_IMAGE_FILE_BYTES)
    except TextFileError as error:
        return None, f"{path.name}: {error}"
    size = _header_size(data)
    if size is None:
        return None, f"cannot decode {path.name} as an image"
    if size[0] < 0 or size[0] * size[1] > MAX_IMAGE_PIXELS:
        claims = (
            f"{size[0]}x{size[1]}" if size[0] > 0 else f"over {2 * (Image.MAX_IMAGE_PIXELS or 0)}"
        )
        return None, (
            f"{path.name} is {claims} pixels; vision reads at most {MAX_IMAGE_PIXELS} "
            f"({MAX_IMAGE_SIDE}x{MAX_IMAGE_SIDE})"
        )
    return data, None


def _header_size(data: bytes) -> tuple[int, int] | None:
    """Width and height from an image file's header, without decoding its pixels; (-1, -1)
    when Pillow itself refuses to open an image that large."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", Image.DecompressionBombWarning)
        try:
            with Image.open(io.BytesIO(data)) as image:
                width, height = image.size
        except Image.DecompressionBombError:
            return -1, -1
        except (UnidentifiedImageError, OSError, ValueError, SyntaxError):
            return None  # SyntaxError: how some of Pillow's parsers report a bad header
    return int(width), int(height)


class FolderSource:
    """The images of a folder in name order, timed at ``fps`` (DESIGN.md §3)."""

    def __init__(self, directory: str | Path, *, fps: float = 60.0) -> None:
        self.directory = Path(directory)
        if not self.directory.is_dir():
            raise UserError(f"frames {directory}: no such folder")
        if not fps > 0:
            raise UserError(f"--fps must be positive, got {fps}")
        self.paths = sorted(
            p for p in self.directory.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES
        )
        if not self.paths:
            suffixes = ", ".join(sorted(IMAGE_SUFFIXES))
            raise UserError(f"frames {directory}: no images ({suffixes}) in the folder")
        self.fps = fps
        self._next = 0

    def read(self) -> CapturedFrame | None:
        if self._next >= len(self.paths):
            return None
        seq = self._next
        self._next += 1
        path = self.paths[seq]
        image, error = read_image(path)
        return CapturedFrame(seq, round(seq * 1e9 / self.fps), image, error, path.name)

    def close(self) -> None:
        self._next = len(self.paths)


class VideoSource:
    """OpenCV VideoCapture: a camera index, a video file, or a stream URL.

    A file is timed by its own timestamps (or ``fps`` if given) and ends; a camera or stream is
    timed by ``clock`` at capture, and a failed read is reported and retried (reopening after
    REOPEN_AFTER_FAILURES failures in a row), so a stalled camera never ends the loop.
    """

    def __init__(
        self,
        target: int | str,
        *,
        fps: float | None = None,
        clock: Callable[[], int] = time.monotonic_ns,
        timeout_ms: int = 2000,
    ) -> None:
        self.target = target
        self.live = isinstance(target, int) or "://" in target
        if not self.live and not Path(str(target)).is_file():
            raise UserError(f"video {target}: no such file")
        if fps is not None and not fps > 0:
            raise UserError(f"--fps must be positive, got {fps}")
        self.fps, self.clock, self.timeout_ms = fps, clock, timeout_ms
        self.name = f"camera {target}" if isinstance(target, int) else str(target)
        self._seq = 0
        self._failures = 0
        self._capture = self._open()
        if not self._capture.isOpened():
            raise UserError(f"video {target}: cannot open (not a video OpenCV can read?)")

    def _open(self) -> cv2.VideoCapture:
        # Timeouts keep a dead stream from blocking read() for ever (FFmpeg backend).
        params = [cv2.CAP_PROP_OPEN_TIMEOUT_MSEC, self.timeout_ms]
        params += [cv2.CAP_PROP_READ_TIMEOUT_MSEC, self.timeout_ms]
        return cv2.VideoCapture(self.target, cv2.CAP_ANY, params)

    def read(self) -> CapturedFrame | None:
        ok, image = self._capture.read()
        seq = self._seq
        if not ok or image is None:
            if not self.live:
                return None
            self._failures += 1
            if self._failures >= REOPEN_AFTER_FAILURES:
                self._capture.release()
                self._capture = self._open()
                self._failures = 0
            return CapturedFrame(seq, self.clock(), None, f"{self.name}: no frame", self.name)
        self._failures = 0
        self._seq += 1
        if self.live:
            t_ns = self.clock()
        elif self.fps is not None:
            t_ns = round(seq * 1e9 / self.fps)
        else:
            t_ns = round(float(self._capture.get(cv2.CAP_PROP_POS_MSEC)) * 1e6)
        return CapturedFrame(seq, t_ns, np.asarray(image, dtype=np.uint8), None, self.name)

    def close(self) -> None:
        self._capture.release()

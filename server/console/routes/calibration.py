"""The calibration page's routes: the newest camera image (raw or with vision's classes painted
on), colour sampling, the four-point homography (server.vision.calibration), apply and save."""

from __future__ import annotations

import asyncio
import json
import os
from pathlib import Path
from typing import Annotated, Literal

import cv2
import numpy as np
import numpy.typing as npt
from fastapi import APIRouter, Body, HTTPException, Query, Response, status

from server.console import schemas
from server.console.routes.deps import Authorised, ConsoleDep, in_loop
from server.console.runtime import Console
from server.field import FieldSpec
from server.vision.calibration import Calibration, homography_from_points
from server.vision.classify import classify_image
from server.vision.pipeline import VisionPipeline
from server.vision.profile import profile_from_samples

router = APIRouter(prefix="/api/calibration", tags=["calibration"])
DIM = 0.35
"""Unclassified pixels are shown at this brightness, so the classes stand out."""


def _field_points() -> list[schemas.FieldPoint]:
    """The presets offered for clicked points: the field's corners and centre."""
    f = FieldSpec()
    hl, hw = f.half_length_m, f.half_width_m
    corners = [("home left", -hl, hw), ("home right", -hl, -hw)]
    corners += [("far right", hl, -hw), ("far left", hl, hw), ("centre", 0.0, 0.0)]
    return [schemas.FieldPoint(name=n, x_m=x, y_m=y) for n, x, y in corners]


def _saved(folder: Path) -> list[str]:
    if not folder.is_dir():
        return []
    return sorted(
        p.stem
        for p in folder.glob("*.json")
        if p.is_file() and schemas.CALIBRATION_NAME.match(p.stem)
    )


def _describe(console: Console) -> schemas.CalibrationInfo:
    calibration = console.loop.calibration
    w, h = calibration.image_size
    return schemas.CalibrationInfo(
        calibration=calibration.to_json(),
        image_size=(w, h),
        classes=[
            schemas.ColourClass(name=c.name, bgr=c.bgr, blob=c.blob)
            for c in calibration.profile.classes
        ],
        field_points=_field_points(),
        saved=_saved(console.settings.calibrations),
        has_frame=console.loop.latest_image is not None,
    )


def overlay_image(frame: npt.NDArray[np.uint8], pipeline: VisionPipeline) -> npt.NDArray[np.uint8]:
    """``frame`` with each pixel vision's blob finder classifies painted in its class's colour
    (its own lookup table), the rest dimmed."""
    profile = pipeline.calibration.profile
    ids = classify_image(frame, profile, lut=pipeline.finder.lut)
    palette = np.array([(0, 0, 0)] + [c.bgr for c in profile.classes], dtype=np.uint8)
    dimmed = (frame.astype(np.float32) * DIM).astype(np.uint8)
    painted: npt.NDArray[np.uint8] = np.where((ids > 0)[..., None], palette[ids], dimmed)
    return painted


@router.get("")
def get_calibration(console: ConsoleDep) -> schemas.CalibrationInfo:
    """The calibration in use, its colour classes, the field's preset points, saved files."""
    return _describe(console)


@router.get("/frame", response_class=Response)
def frame(
    console: ConsoleDep,
    overlay: bool = False,
    kind: Annotated[Literal["png", "jpeg"], Query(alias="format")] = "png",
) -> Response:
    """The newest camera image (PNG is lossless: sample colours from it), or with the classes
    vision sees painted on (``overlay=true``)."""
    image = console.loop.latest_image
    if image is None:
        raise HTTPException(status.HTTP_503_SERVICE_UNAVAILABLE, "no camera frame yet")
    if overlay:
        image = overlay_image(image, console.loop.pipeline)
    ok, data = cv2.imencode(".png" if kind == "png" else ".jpg", image)
    if not ok:
        raise HTTPException(status.HTTP_500_INTERNAL_SERVER_ERROR, "cannot encode the frame")
    return Response(
        data.tobytes(), media_type=f"image/{kind}", headers={"Cache-Control": "no-store"}
    )


async def _apply(console: Console, calibration: Calibration, by: str) -> None:
    """Build the new pipeline here (its tables take a moment), swap it in at the next tick."""
    pipeline = await asyncio.to_thread(VisionPipeline, calibration)
    loop = console.loop
    await in_loop(console, lambda: loop.apply_pipeline(pipeline, by))


def _unprocessable(error: Exception) -> HTTPException:
    return HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, str(error))


@router.post("/samples", dependencies=Authorised)
async def samples(
    console: ConsoleDep, body: Annotated[schemas.SamplesIn, Body()]
) -> schemas.SamplesOut:
    """A new colour profile with ``class_name`` fitted to the sampled colours (the other
    classes kept); applied to vision at the next tick unless ``apply`` is false."""
    calibration = console.loop.calibration
    try:
        profile = profile_from_samples({body.class_name: body.bgr}, base=calibration.profile)
        new = calibration.with_profile(profile)
    except ValueError as error:
        raise _unprocessable(error) from None
    if body.apply:
        await _apply(console, new, f"colour {body.class_name}: {len(body.bgr)} samples")
    return schemas.SamplesOut(
        class_name=body.class_name,
        samples=len(body.bgr),
        applied=body.apply,
        colour_profile=profile.to_json(),
    )


@router.post("/homography", dependencies=Authorised)
async def homography(
    console: ConsoleDep, body: Annotated[schemas.HomographyIn, Body()]
) -> schemas.HomographyOut:
    """The pixel-to-field homography through the clicked points and its RMS error in metres;
    with ``apply`` vision uses it from the next tick."""
    old = console.loop.calibration
    w, h = old.image_size
    for i, pair in enumerate(body.points):
        u, v = pair.px
        if not (0 <= u < w and 0 <= v < h):
            raise _unprocessable(
                ValueError(f"points[{i}].px {[u, v]} is outside the {w}x{h} image")
            )
    px = np.array([p.px for p in body.points], dtype=np.float64)
    field_m = np.array([p.field_m for p in body.points], dtype=np.float64)
    try:
        H, error_m = homography_from_points(
            px, field_m, camera_matrix=old.camera_matrix, dist_coeffs=old.dist_coeffs
        )
        new = Calibration(
            old.image_size,
            H,
            old.camera_matrix,
            old.dist_coeffs,
            old.camera_position_m,
            old.profile,
            old.markers,
        )
    except ValueError as error:
        raise _unprocessable(error) from None
    residuals = np.linalg.norm(new.px_to_field(px) - field_m, axis=1)
    if body.apply:
        await _apply(console, new, f"homography from {len(body.points)} points")
    return schemas.HomographyOut(
        homography=H.tolist(),
        error_m=error_m,
        residuals_m=residuals.tolist(),
        applied=body.apply,
        calibration=new.to_json(),
    )


@router.post("/apply", dependencies=Authorised)
async def apply(
    console: ConsoleDep, body: Annotated[schemas.ApplyIn, Body()]
) -> schemas.CalibrationInfo:
    """Use a whole calibration (file form) from the next tick; it must be for this camera's
    image size."""
    try:
        calibration = Calibration.from_json(body.calibration)
    except (ValueError, TypeError) as error:
        raise _unprocessable(ValueError(f"calibration: {error}")) from None
    await _apply(console, calibration, "calibration applied")
    return _describe(console)


@router.post("/save", dependencies=Authorised)
def save(console: ConsoleDep, body: Annotated[schemas.SaveIn, Body()]) -> schemas.CalibrationSaved:
    """Write the calibration in use to ``<calibrations>/<name>.json`` (``--calibration`` reads
    it back)."""
    folder = console.settings.calibrations
    path = folder / f"{body.name}.json"
    text = json.dumps(console.loop.calibration.to_json(), indent=2) + "\n"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(".json.tmp")
        partial.write_text(text, encoding="utf-8")
        os.replace(partial, path)  # a reader never sees half a file
    except OSError as error:
        raise HTTPException(
            status.HTTP_507_INSUFFICIENT_STORAGE,
            f"calibration {body.name}: cannot write it ({error.strerror})",
        ) from None
    return schemas.CalibrationSaved(
        name=body.name, file=f"{folder.name}/{path.name}", bytes=len(text)
    )

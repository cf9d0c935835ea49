"""Recordings and replay (DESIGN.md §4): the list, a recording's events, the frame at a time,
what-if re-planning, bookmarks, and ``WS /ws/replay``. Served live and in review mode alike.

A name is checked by the library before any file is touched (404 for anything that is not a
recording of its folder); a file that cannot be replayed answers 409 with the reason.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
from typing import Annotated

from fastapi import (
    APIRouter,
    Depends,
    FastAPI,
    HTTPException,
    Query,
    Request,
    WebSocket,
    WebSocketDisconnect,
    status,
)
from fastapi.responses import PlainTextResponse

from server.console import schemas, views
from server.console.presets import PresetError, PresetStore
from server.console.replay import FrameSource, ReplayError, ReplaySession
from server.console.routes.deps import Authorised
from server.console.security import origin_allowed
from server.console.stream import accept_keys
from server.console.ticks import LoopEvent
from server.maps.inspect import FieldKeyError, parse_field_key
from server.maps.params import ParamError
from server.recording import series, whatif
from server.recording.catalogue import RecordingError
from server.recording.chunks import TickRecord
from server.recording.library import Entry, Library, NoSuchRecordingError
from server.recording.reader import RecordingReader
from server.snapshot import plan_to_dict, world_to_dict

router = APIRouter(tags=["recordings"])
LIVE = "live"
"""The name of the live backlog (the last 30 s) in ``/ws/replay``: instant replay."""
SEND_EVERY_S = 1 / 60
MAX_CLIENT_MESSAGE_BYTES = 4096


def get_library(request: Request) -> Library:
    library: Library | None = getattr(request.app.state, "library", None)
    if library is None:
        raise HTTPException(status.HTTP_503_SERVICE_UNAVAILABLE, "no recordings are served")
    return library


LibraryDep = Annotated[Library, Depends(get_library)]


def _reader(library: Library, name: str) -> RecordingReader:
    try:
        return library.reader(name)
    except NoSuchRecordingError as error:
        raise HTTPException(status.HTTP_404_NOT_FOUND, str(error)) from None
    except RecordingError as error:
        raise HTTPException(status.HTTP_409_CONFLICT, str(error)) from None


def _event(event: LoopEvent) -> schemas.Event:
    return schemas.Event(t_ns=event.t_ns, kind=event.kind, detail=event.detail)


def _entry(entry: Entry) -> schemas.RecordingOut:
    info = entry.info
    match = info.metadata.get("match", {})
    return schemas.RecordingOut(
        name=info.path.name,
        start_ns=info.start_ns,
        end_ns=info.end_ns,
        duration_s=round(info.duration_s, 3),
        size_bytes=info.size_bytes,
        finished=info.finished,
        status=info.status,
        reason=info.reason,
        started_utc=match.get("started_utc"),
        version=match.get("version"),
        current=entry.current,
        score=schemas.Score(goals_for=entry.goals_for, goals_against=entry.goals_against),
        events=entry.events,
    )


@router.get("/api/recordings", response_model_by_alias=True)
async def recordings(request: Request, library: LibraryDep) -> schemas.RecordingsOut:
    """Every recording: finished, recovered, unfinished (``.part``) or damaged, with why."""
    entries = await asyncio.to_thread(library.entries)
    recorder = library.current()
    return schemas.RecordingsOut(
        recordings=[_entry(e) for e in entries],
        recording=recorder is not None and recorder.alarm is None,
        current=None if recorder is None else recorder.path.name,
    )


@router.get("/api/recordings/{name}/events")
async def events(name: str, library: LibraryDep) -> schemas.EventsOut:
    """Goals, free balls, locks, halts, failures, parameter changes, bookmarks, alarms."""
    try:
        found = await asyncio.to_thread(library.events, name)
    except NoSuchRecordingError as error:
        raise HTTPException(status.HTTP_404_NOT_FOUND, str(error)) from None
    except RecordingError as error:
        raise HTTPException(status.HTTP_409_CONFLICT, str(error)) from None
    return schemas.EventsOut(events=[_event(e) for e in found])


@router.get("/api/recordings/{name}/frame")
async def frame(
    name: str, library: LibraryDep, t_ns: Annotated[int, Query(ge=0)]
) -> schemas.FrameOut:
    """The newest recorded tick at or before log time ``t_ns``."""
    reader = _reader(library, name)
    try:
        tick = await asyncio.to_thread(reader.tick_at, t_ns)
    except RecordingError as error:
        raise HTTPException(status.HTTP_409_CONFLICT, str(error)) from None
    if tick is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"{name}: no ticks recorded")
    return schemas.FrameOut(
        t_ns=tick.t_ns,
        seq=tick.seq,
        world=schemas.WorldSnapshot.model_validate(world_to_dict(tick.world)),
        plan=None
        if tick.plan is None
        else schemas.PlanSnapshot.model_validate(plan_to_dict(tick.plan)),
        params=tick.params.as_dict(),
        state=tick.state,
        events=[_event(e) for e in tick.events],
    )


@router.get("/api/recordings/{name}/fields")
async def fields_at(
    name: str,
    request: Request,
    key: Annotated[str, Query(max_length=80)],
    t_ns: Annotated[int, Query(ge=0)],
) -> schemas.FieldDetail:
    """A working field of the replayed tick at or before ``t_ns`` (of a recording, or of the
    live backlog: ``live``), exactly, by element: the hover probe's values in replay."""
    try:
        parsed = parse_field_key(key)
    except FieldKeyError as error:
        raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, str(error)) from None
    try:
        source = await asyncio.to_thread(_source, request.app, name)
        tick = await asyncio.to_thread(source.tick_at, t_ns)
    except NoSuchRecordingError as error:
        raise HTTPException(status.HTTP_404_NOT_FOUND, str(error)) from None
    except RecordingError as error:
        raise HTTPException(status.HTTP_409_CONFLICT, str(error)) from None
    if tick is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"{name}: no ticks recorded")
    try:
        return await asyncio.to_thread(views.field_detail, tick, parsed)
    except views.NoSuchFieldError as error:
        raise HTTPException(status.HTTP_404_NOT_FOUND, str(error)) from None


def _preset_weights(request: Request, preset: str) -> dict[str, float]:
    """Every weight of a saved preset (a tune's best, say), to re-plan with in place of the
    recorded ones: 404 for no such preset, 422 for one that does not load."""
    store: PresetStore = request.app.state.tune.presets
    try:
        return store.load(preset).as_dict()
    except PresetError as error:
        code = 404 if "no preset" in str(error) else status.HTTP_422_UNPROCESSABLE_CONTENT
        raise HTTPException(code, str(error)) from None


@router.post("/api/recordings/{name}/whatif")
async def what_if(
    name: str,
    body: schemas.WhatIfIn,
    library: LibraryDep,
    request: Request,
    preset: Annotated[str | None, Query(max_length=40)] = None,
) -> schemas.WhatIfOut:
    """Re-plan the recorded worlds with ``params`` on top; with ``{}`` nothing changes. With
    ``?preset=NAME`` the preset's weights replace the recorded ones (``params`` still on top):
    a tuned preset A/B'd against the weights the match was played with."""
    reader = _reader(library, name)
    overrides = {**(_preset_weights(request, preset) if preset else {}), **body.params}
    try:
        reader.params_at(0).updated(overrides)  # one clear 422 before any work
    except ParamError as error:
        raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, f"params.{error}") from None
    if body.t_ns is not None:
        rec = await asyncio.to_thread(reader.record_at, body.t_ns)
        one = None if rec is None else whatif.planned(rec)
        ticks = [] if one is None else [one]
        result = await asyncio.to_thread(
            whatif.replan, ticks, reader.params_at, overrides, keep_all=True
        )
    else:
        lo, hi = body.from_ns, body.to_ns
        if lo is not None and hi is not None and hi < lo:
            raise HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, "to_ns is before from_ns")
        result = await asyncio.to_thread(library.whatif.replan, reader, lo, hi, overrides)
    return schemas.WhatIfOut.model_validate(result.as_dict())


SERIES_MAX_ROWS = 2000
SERIES_MAX_NS = 15 * 60 * 1_000_000_000


async def _series_ticks(library: Library, name: str, from_ns: int, to_ns: int) -> list[TickRecord]:
    if to_ns < from_ns or to_ns - from_ns > SERIES_MAX_NS:
        raise HTTPException(
            status.HTTP_422_UNPROCESSABLE_CONTENT, "from_ns..to_ns: at most 15 minutes, in order"
        )
    reader = _reader(library, name)
    try:
        return await asyncio.to_thread(lambda: list(reader.records(from_ns, to_ns)))
    except RecordingError as error:
        raise HTTPException(status.HTTP_409_CONFLICT, str(error)) from None


@router.get("/api/recordings/{name}/series")
async def series_of(
    name: str,
    library: LibraryDep,
    from_ns: Annotated[int, Query(ge=0)],
    to_ns: Annotated[int, Query(ge=0)],
) -> schemas.SeriesOut:
    """Ball speed, possession, per-stage latency (us) and radio rate per tick in a range, for
    the plots (at most 2000 rows, evenly thinned)."""
    ticks = await _series_ticks(library, name, from_ns, to_ns)
    every = max(1, -(-len(ticks) // SERIES_MAX_ROWS))
    return schemas.SeriesOut(
        columns=list(series.COLUMNS), rows=series.rows(ticks, every), every=every
    )


@router.get("/api/recordings/{name}/series.csv", response_class=PlainTextResponse)
async def series_csv(
    name: str,
    library: LibraryDep,
    from_ns: Annotated[int, Query(ge=0)],
    to_ns: Annotated[int, Query(ge=0)],
) -> PlainTextResponse:
    """The same rows for every tick of the range, as CSV (a download)."""
    ticks = await _series_ticks(library, name, from_ns, to_ns)
    filename = f"{name.removesuffix('.mcap')}-{from_ns}-{to_ns}.csv"
    return PlainTextResponse(
        series.as_csv(series.rows(ticks)),
        media_type="text/csv",
        headers={"Content-Disposition": f'attachment; filename="{filename}"'},
    )


@router.post("/api/recordings/{name}/bookmarks", dependencies=Authorised)
async def bookmark(name: str, body: schemas.BookmarkIn, library: LibraryDep) -> schemas.Event:
    """A bookmark at ``t_ns`` (the token guards it, as every change does)."""
    try:
        event = await asyncio.to_thread(library.add_bookmark, name, body.t_ns, body.label)
    except NoSuchRecordingError as error:
        raise HTTPException(status.HTTP_404_NOT_FOUND, str(error)) from None
    return _event(event)


# --- WS /ws/replay -------------------------------------------------------------------------------


def _source(app: FastAPI, name: str) -> FrameSource:
    """The recording ``name`` names, or the live backlog (``live``: instant replay)."""
    if name == LIVE:
        console = getattr(app.state, "console", None)
        if console is None:
            raise NoSuchRecordingError("no live match here (review mode)")
        backlog: FrameSource = console.backlog
        return backlog
    library: Library | None = getattr(app.state, "library", None)
    if library is None:
        raise NoSuchRecordingError("no recordings are served")
    return library.reader(name)


@router.websocket("/ws/replay")
async def replay(websocket: WebSocket, name: str = "") -> None:
    extra = getattr(websocket.app.state, "allowed_origins", ())
    if not origin_allowed(websocket, extra):
        await websocket.close(code=status.WS_1008_POLICY_VIOLATION)
        return
    await websocket.accept()
    try:
        source = await asyncio.to_thread(_source, websocket.app, name)
    except (NoSuchRecordingError, RecordingError) as error:
        await websocket.send_text(_error(str(error)))
        await websocket.close(code=status.WS_1008_POLICY_VIOLATION)
        return
    session = ReplaySession(source)
    first = await asyncio.to_thread(source.tick_at, source.start_ns)
    if first is None:
        await websocket.send_text(_error("nothing recorded"))
        await websocket.close()
        return
    hello = schemas.ReplayHello(
        **views.hello_for(first.world.field, first.params, first).model_dump(),
        replay=schemas.ReplayStatus(name=name, **session.status()),
    )
    await websocket.send_text(hello.model_dump_json())
    session.sent_seq = first.seq
    await websocket.send_bytes(await asyncio.to_thread(session.frame, first))  # drawn at once
    inbox: asyncio.Queue[str | None] = asyncio.Queue(64)
    reader = asyncio.create_task(_read(websocket, inbox))
    try:
        await _drive(websocket, session, inbox)
    except (WebSocketDisconnect, RuntimeError, OSError):
        pass  # the client went away mid-send
    finally:
        reader.cancel()
        with contextlib.suppress(asyncio.CancelledError, Exception):
            await reader


async def _drive(
    websocket: WebSocket, session: ReplaySession, inbox: asyncio.Queue[str | None]
) -> None:
    while True:
        try:
            text = await asyncio.wait_for(inbox.get(), SEND_EVERY_S)
        except TimeoutError:
            text = ""
        if text is None:
            return
        if text:
            await websocket.send_text(_handle(session, text))
        was_playing = session.playing
        try:
            tick = await asyncio.to_thread(session.advance)
        except RecordingError as error:  # a damaged chunk: say so, stop there, stay connected
            session.playing = False
            await websocket.send_text(_error(str(error)))
            continue
        if tick is not None:
            await websocket.send_bytes(await asyncio.to_thread(session.frame, tick))
        if was_playing and not session.playing:
            await websocket.send_text(_status(session))


def _status(session: ReplaySession) -> str:
    return schemas.ReplayStatus(**session.status()).model_dump_json()


def _error(message: str) -> str:
    return schemas.StreamError(message=message).model_dump_json()


def _subscribe(session: ReplaySession, fields: object) -> str:
    if not isinstance(fields, list):
        return _error("fields: expected a list of field keys")
    accepted, rejected = accept_keys(fields)
    session.keys = tuple(accepted)
    session.sent_seq = None  # send the frame under the cursor again, with its fields
    return schemas.Subscribed(fields=accepted, rejected=rejected).model_dump_json()


def _handle(session: ReplaySession, text: str) -> str:
    """The answer to one client message: the status, a subscription's answer, or an error."""
    if len(text) > MAX_CLIENT_MESSAGE_BYTES:
        return _error(f"messages are at most {MAX_CLIENT_MESSAGE_BYTES} bytes")
    try:
        request = json.loads(text)
    except json.JSONDecodeError as error:
        return _error(f"malformed JSON: {error.msg}")
    if not isinstance(request, dict):
        return _error("expected a JSON object")
    if request.get("type") == "subscribe":
        return _subscribe(session, request.get("fields"))
    try:
        session.handle(request)
    except ReplayError as error:
        return _error(str(error))
    return _status(session)


async def _read(websocket: WebSocket, inbox: asyncio.Queue[str | None]) -> None:
    try:
        while True:
            message = await websocket.receive()
            if message["type"] == "websocket.disconnect":
                break
            text = message.get("text")
            if text is None:
                text = json.dumps({"op": "binary"})  # answered with an error, not a drop
            await inbox.put(text)
    except (WebSocketDisconnect, RuntimeError, OSError):
        pass
    finally:
        with contextlib.suppress(asyncio.QueueFull):
            inbox.put_nowait(None)

"""`GET /api/presets/{slug}/thumbnail`: a small picture of a preset's scene for the gallery.

The reference renderer draws the preset's scene with its viewport scaled (aspect kept) to fit
THUMBNAIL_BOX, through the render pool and the render cache: the cache key (and the ETag) is that
of the canonical thumbnail scene, so an edit of the scene gives a new picture and the same scene,
in any preset, one render. A gallery asks for many at once: at most one thumbnail per render
worker is in the pool at a time, the others wait here, so that a class opening the gallery never
fills the pool's queue and gets students' own renders refused.
"""

from __future__ import annotations

import asyncio
import math
import re
from typing import Annotated, Any

from fastapi import APIRouter, Header, Path, Request, Response
from starlette.concurrency import run_in_threadpool

from ...db import crud
from ...presets.metadata import SLUG_MAX, SLUG_PATTERN
from ..cache import etag_matches
from ..deps import AppState, StateDep
from ..errors import ApiError, responses
from ..render_pool import RenderJob
from ..scenes import PreparedScene, key_of, parse, prepare

router = APIRouter(tags=["presets"])

THUMBNAIL_BOX = (192, 144)  # width, height: the scene's viewport is scaled to fit, its aspect kept
RENDERER = "reference"

SlugPath = Annotated[str, Path(description="the preset's slug", max_length=200)]


def thumbnail_size(width: int, height: int, box: tuple[int, int] = THUMBNAIL_BOX,
                   max_pixels: int | None = None) -> tuple[int, int]:
    """The viewport of the thumbnail: `width` x `height` scaled to fit `box` (up or down), and within
    `max_pixels` (the server's limit on a render), at least 1 x 1."""
    scale = min(box[0] / width, box[1] / height)
    if max_pixels is not None and width * height * scale * scale > max_pixels:
        scale = math.sqrt(max_pixels / (width * height))
    return (max(1, min(box[0], math.floor(width * scale + 0.5))),
            max(1, min(box[1], math.floor(height * scale + 0.5))))


def _stored_scene(state: AppState, slug: str) -> dict[str, Any]:
    """The scene of a lesson or of an instructor's preset (not deleted); 404 otherwise."""
    lesson = state.lessons.lessons.get(slug)
    if lesson is not None:
        return lesson.scene
    if len(slug) > SLUG_MAX or re.match(SLUG_PATTERN, slug) is None:
        raise ApiError(404, f"no preset {slug!r}")
    with state.sessions() as session:
        try:
            return crud.get_preset(session, slug=slug).scene
        except crud.PresetNotFoundError as exc:
            if exc.deleted is not None:
                raise ApiError(404, f"preset {slug!r} was deleted at {exc.deleted.isoformat()}: "
                                    "a deleted preset has no thumbnail") from None
            raise ApiError(404, f"no preset {slug!r}") from None


def thumbnail_scene(state: AppState, slug: str) -> PreparedScene:
    """The preset's scene at the thumbnail's viewport, checked and made canonical (blocking: a thread runs it)."""
    data = _stored_scene(state, slug)
    viewport = parse(data, "scene").viewport
    width, height = thumbnail_size(viewport.width, viewport.height, max_pixels=state.settings.max_viewport_pixels)
    return prepare({**data, "viewport": {"width": width, "height": height}}, renderer=RENDERER,
                   policy=state.jobs.policy, triangles_of=state.meshes.triangles, prefix="scene")


def _slots(request: Request, state: AppState) -> asyncio.Semaphore:
    """The app's thumbnail slots (one fewer than the render workers, so a gallery never takes every worker
    from the students' renders; one with a single worker), made in the running loop: a semaphore belongs
    to one loop, and an app may be served by another loop later (test clients, one after another)."""
    loop = asyncio.get_running_loop()
    held = getattr(request.app.state, "lightlab_thumbnail_slots", None)
    if isinstance(held, tuple) and held[0] is loop:
        slots: asyncio.Semaphore = held[1]
        return slots
    slots = asyncio.Semaphore(max(1, state.settings.render_workers - 1))
    request.app.state.lightlab_thumbnail_slots = (loop, slots)
    return slots


@router.get(
    "/presets/{slug}/thumbnail",
    summary="A small picture of a preset",
    response_class=Response,
    responses={
        200: {"content": {"image/png": {"schema": {"type": "string", "format": "binary"}}},
              "description": f"The preset's scene drawn by the reference renderer with its viewport scaled to fit "
                             f"{THUMBNAIL_BOX[0]} x {THUMBNAIL_BOX[1]} (aspect kept), as an opaque RGB PNG. "
                             "`ETag` identifies the scene drawn (an edit changes it); `Cache-Control: no-cache` "
                             "has the browser keep it and ask with `If-None-Match` (304) whether it changed."},
        304: {"description": "Not modified: `If-None-Match` named the ETag of the preset's current scene"},
        **responses(404, 422, 501, 503, 504),
    },
)
async def thumbnail(
    slug: SlugPath,
    request: Request,
    state: StateDep,
    if_none_match: Annotated[str | None, Header(description="an ETag from an earlier thumbnail")] = None,
) -> Response:
    """A lesson's or an instructor preset's thumbnail (a deleted preset has none: 404)."""
    prepared = await run_in_threadpool(thumbnail_scene, state, slug)
    key = key_of(prepared, RENDERER)
    etag = f'"{key}"'
    headers = {"ETag": etag, "Cache-Control": "no-cache"}
    if etag_matches(if_none_match, etag):
        return Response(status_code=304, headers=headers)
    png = state.cache.get(key)
    hit = png is not None
    if png is None:
        async with _slots(request, state):
            # exempt from the client's limits: the presets are few and each is drawn once, then cached
            png, hit = await state.jobs.cached(request, key, RenderJob(prepared.canonical, RENDERER),
                                               scene_prefix="scene", exempt=True)
    headers["X-Lightlab-Cache"] = "hit" if hit else "miss"
    return Response(png, media_type="image/png", headers=headers)

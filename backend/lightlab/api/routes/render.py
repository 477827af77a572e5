"""`POST /api/render`: a scene in, its PNG out, from a cache keyed by the canonical scene."""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Header, Query, Request, Response

from ..cache import etag_matches
from ..deps import StateDep
from ..errors import ApiError, responses
from ..render_pool import RenderJob
from ..scenes import key_of
from ..schemas import SCENE_REF

router = APIRouter(tags=["render"])

Renderer = Literal["reference", "opengl"]  # the fixed-function renderers (what /api/compare compares with)
DrawRenderer = Literal["reference", "opengl", "pyrender"]  # pyrender: the "then and now" PBR image

SCENE_BODY = {
    "requestBody": {
        "required": True,
        "description": "A scene in the lab's format (`docs/scene-format.md` in the repository)",
        "content": {"application/json": {"schema": {"$ref": SCENE_REF}}},
    }
}


def require_available(state: StateDep, renderer: str) -> None:
    """501 for a renderer this server cannot run (Mesa missing), before any work is done."""
    reason = state.unavailable_renderers.get(renderer)
    if reason is not None:
        raise ApiError(501, f"renderer: {renderer!r} cannot run on this server: {reason}", "renderer")


@router.post(
    "/render",
    summary="Draw a scene",
    response_class=Response,
    responses={
        200: {"content": {"image/png": {"schema": {"type": "string", "format": "binary"}}},
              "description": "The frame as an opaque RGB PNG of the viewport's size. `ETag` identifies the scene "
                             "and renderer; `X-Lightlab-Cache` says hit or miss."},
        304: {"description": "Not modified: `If-None-Match` named this scene's ETag"},
        **responses(400, 413, 422, 429, 501, 503, 504),
    },
    openapi_extra=SCENE_BODY,
)
async def render(
    request: Request,
    state: StateDep,
    renderer: Annotated[DrawRenderer, Query(description="which renderer draws it: `reference`, `opengl` (Mesa's "
                                            "fixed-function pipeline) or `pyrender` (pyrender's physically based "
                                            "pipeline, the scene mapped to metallic-roughness: a different model, "
                                            "not the fixed-function image)")] = "reference",
    if_none_match: Annotated[str | None, Header(description="an ETag from an earlier render")] = None,
) -> Response:
    """The scene drawn by `renderer`. Identical scenes (after validation, whatever their key order,
    spacing or left-out defaults) are drawn once and then served from the cache."""
    require_available(state, renderer)
    body = await request.body()
    prepared = await state.jobs.prepare(request, body, renderer=renderer)
    key = key_of(prepared, renderer)
    etag = f'"{key}"'
    headers = {"ETag": etag, "Cache-Control": "no-cache"}
    if etag_matches(if_none_match, etag):
        return Response(status_code=304, headers=headers)
    png, hit = await state.jobs.cached(request, key, RenderJob(prepared.canonical, renderer))
    headers["X-Lightlab-Cache"] = "hit" if hit else "miss"
    return Response(png, media_type="image/png", headers=headers)

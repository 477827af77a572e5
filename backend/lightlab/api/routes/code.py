"""The scene as its OpenGL program, and a program (in the lab's subset of C) back to its scene."""

from __future__ import annotations

import json

from fastapi import APIRouter, Request

from ..deps import StateDep
from ..errors import ApiError, responses
from ..render_pool import CodeJob, ReadCodeJob
from ..schemas import CodeFold, CodeNumber, CodePublic, CodeScene
from .render import SCENE_BODY

router = APIRouter(prefix="/code", tags=["code"])

PROGRAM_BODY = {
    "requestBody": {
        "required": True,
        "description": "A C program: the lab's own (`POST /api/code`), or one written by hand in the same subset",
        "content": {"text/plain": {"schema": {"type": "string"}}},
    }
}


@router.post("", summary="The OpenGL program of a scene", response_model=CodePublic,
             responses=responses(400, 413, 422, 429, 503, 504), openapi_extra=SCENE_BODY)
async def write_code(request: Request, state: StateDep) -> CodePublic:
    """The complete C program that draws the scene (as `lightlab code` writes it): it builds into a
    GLUT window, or with `-DLIGHTLAB_OFFSCREEN` into one frame through OSMesa. `numbers` says which
    scene field each number stands for, `folds` which lines hold a mesh's arrays."""
    body = await request.body()
    prepared = await state.jobs.prepare(request, body, renderer="reference")
    text, numbers, folds = await state.jobs.run(request, CodeJob(prepared.canonical))
    return CodePublic(code=text, numbers=[CodeNumber(line=a, start=b, end=c, path=d) for a, b, c, d in numbers],
                      folds=[CodeFold(first=a, last=b, label=c) for a, b, c in folds])


@router.post("/read", summary="The scene a program draws", response_model=CodeScene,
             responses=responses(400, 413, 422, 429, 503, 504), openapi_extra=PROGRAM_BODY)
async def read_code(request: Request, state: StateDep) -> CodeScene:
    """Read a program in the lab's subset of C back into a scene. What the reader cannot take is
    a 422 naming its line (`path`: `line 12`) and what it takes instead."""
    body = await request.body()
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError:
        raise ApiError(400, "the program is not UTF-8 text") from None
    if "\0" in text:
        raise ApiError(400, "the program holds a NUL character")
    if not text.strip():
        raise ApiError(400, "the request has no program: send the C program as the body (text/plain)")
    canonical = await state.jobs.run(request, ReadCodeJob(text))
    return CodeScene(scene=json.loads(canonical))

"""`POST /api/compare`: an image of a scene (as the browser drew it) against the server's render of it."""

from __future__ import annotations

import base64
import io
from typing import get_args

from fastapi import APIRouter, Request
from PIL import Image, UnidentifiedImageError

from ..cache import cache_key
from ..deps import StateDep
from ..errors import ApiError, responses
from ..render_pool import CompareJob
from ..schemas import SCENE_REF, CompareResult
from ._multipart import file_field, multipart_body, read_form, read_limited, text_field
from .render import Renderer, require_available

router = APIRouter(tags=["compare"])

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

COMPARE_BODY = multipart_body(
    {
        "scene": {"allOf": [{"$ref": SCENE_REF}], "description": "the scene, as JSON text"},
        "image": {"type": "string", "format": "binary", "description": "a PNG of the scene's viewport size"},
        "renderer": {"type": "string", "enum": list(get_args(Renderer)), "default": "reference",
                     "description": "the renderer the image is compared with"},
    },
    required=["scene", "image"],
    encoding={"scene": {"contentType": "application/json"}, "image": {"contentType": "image/png"}},
)


def _declared_size(data: bytes) -> tuple[int, int] | None:
    """The width and height a PNG's IHDR chunk declares (without Pillow), or None."""
    if len(data) >= 24 and data[:8] == PNG_SIGNATURE and data[12:16] == b"IHDR":
        return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    return None


def _check_png(data: bytes, width: int, height: int) -> None:
    """400 for a file that is not a PNG, 422 for one of the wrong size (read from its header only).

    `Image.open` reads the header and no pixels, so an image whose header declares another size
    than the viewport (a decompression bomb among them) is refused before any pixel is decoded.
    """
    try:
        with Image.open(io.BytesIO(data)) as im:
            fmt, size = im.format, im.size
    except Image.DecompressionBombError:  # a plain Exception, not an OSError: Pillow refused the header
        declared = _declared_size(data)
        what = f"{declared[0]}x{declared[1]}" if declared else "larger than the server reads"
        raise ApiError(422, f"image: is {what}, the scene's viewport is {width}x{height}", "image") from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
        raise ApiError(400, f"image: not a readable PNG ({exc})", "image") from None
    if fmt != "PNG":
        raise ApiError(400, f"image: must be a PNG (got {fmt})", "image")
    if size != (width, height):
        raise ApiError(422, f"image: is {size[0]}x{size[1]}, the scene's viewport is {width}x{height}", "image")


@router.post(
    "/compare",
    summary="Compare an image with the server's render",
    response_model=CompareResult,
    responses=responses(400, 413, 422, 429, 501, 503, 504),
    openapi_extra=COMPARE_BODY,
)
async def compare(request: Request, state: StateDep) -> CompareResult:
    """The lab's comparison (docs/rasterization.md) of `image` against the scene drawn by `renderer`, with the reference
    renderer's triangle-id buffer deciding which differences lie on edges, and a diff heatmap."""
    settings = state.settings
    async with read_form(request, expected='a "scene" field (JSON) and an "image" part (PNG)',
                         max_part_bytes=settings.max_scene_bytes) as form:
        scene_text = text_field(form, "scene")
        renderer = text_field(form, "renderer", required=False) or "reference"
        if renderer not in get_args(Renderer):
            raise ApiError(422, f"renderer: must be one of {', '.join(get_args(Renderer))} (got {renderer!r:.40})",
                           "renderer")
        require_available(state, renderer)
        assert scene_text is not None
        prepared = await state.jobs.prepare(request, scene_text, renderer=renderer, prefix="scene")
        image = await read_limited(file_field(form, "image"), "image", settings.max_image_bytes)
        _check_png(image, prepared.width, prepared.height)
    figures, heatmap_png = await state.jobs.run(request, CompareJob(prepared.canonical, image, renderer),
                                                scene_prefix="scene",
                                                remember=cache_key(prepared.canonical, f"compare/{renderer}"))
    return CompareResult(renderer=renderer, **figures, heatmap_png_base64=base64.b64encode(heatmap_png).decode())

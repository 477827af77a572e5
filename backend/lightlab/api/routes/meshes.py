"""Meshes: upload a file (stored by content id), and fetch any mesh as the arrays the renderers draw."""

from __future__ import annotations

import gzip
from pathlib import PurePosixPath
from typing import Annotated

from fastapi import APIRouter, Path, Request, Response
from starlette.concurrency import run_in_threadpool

from ...meshes import AssetError
from ...meshes.assets import FORMATS, UploadQuotaError
from ..deps import StateDep
from ..errors import ApiError, responses
from ..meshstore import is_mesh_name
from ..render_pool import MeshJob, MeshJsonJob
from ..schemas import MeshData, MeshInfo, ShippedMesh, ShippedMeshes
from ._multipart import file_field, multipart_body, read_form, read_limited

router = APIRouter(prefix="/meshes", tags=["meshes"])

UPLOAD_BODY = multipart_body(
    {"file": {"type": "string", "format": "binary",
              "description": f"a mesh file; its type from the extension: {', '.join(FORMATS)}"}},
    required=["file"],
)


@router.post(
    "",
    summary="Upload a mesh file",
    status_code=201,
    response_model=MeshInfo,
    responses={200: {"model": MeshInfo, "description": "The same file was uploaded before"},
               201: {"description": "Stored: use it in a scene as `{\"asset\": id}`"},
               **responses(400, 413, 422, 429, 503, 504, 507)},
    openapi_extra=UPLOAD_BODY,
)
async def upload_mesh(request: Request, state: StateDep, response: Response) -> MeshInfo:
    """OBJ, STL, PLY, OFF or GLB, read with trimesh and stored under the sha256 of the file. A broken
    or hostile file, or one over the limits (file size, triangles), gets 400 or 413 saying why. Past the
    upload quota the oldest upload that no preset or exercise uses is removed; 507 when none can be."""
    settings = state.settings
    async with read_form(request, expected='a "file" part (the mesh file)', max_part_bytes=64 * 1024) as form:
        upload = file_field(form, "file")
        suffix = PurePosixPath(upload.filename or "").suffix.lower().lstrip(".")
        if not suffix:
            raise ApiError(400, f"file: the file name must end in its type: .{', .'.join(FORMATS)} "
                                f"(got {upload.filename!r})", "file")
        if suffix not in FORMATS:
            raise ApiError(400, f"file: unsupported mesh format .{suffix} (allowed: .{', .'.join(FORMATS)})", "file")
        data = await read_limited(upload, "file", settings.max_upload_bytes)
        if not data:
            raise ApiError(400, "file: the file is empty", "file")
    # This replica's folder is a cache of the database's uploads: its worker may make room in it freely.
    ident, vertex_count, triangle_count, _ = await state.jobs.run(
        request, MeshJob(data, suffix, settings.max_upload_triangles, quota_bytes=settings.upload_quota_bytes,
                         min_free_bytes=settings.min_free_disk_bytes), asset_status=400)
    try:
        lessons = [lesson.scene for lesson in state.lessons.lessons.values()]
        created = await run_in_threadpool(state.meshes.save, ident, lessons)
    except UploadQuotaError as exc:
        raise ApiError(507, str(exc)) from None
    except FileNotFoundError:  # another upload made room in this replica's cache in between
        raise ApiError(503, "the upload was stored but removed again before it was saved (many uploads at "
                            "once): send it again", headers={"Retry-After": "1"}) from None
    state.meshes.remember(ident, vertex_count, triangle_count)
    response.status_code = 201 if created else 200
    response.headers["Location"] = f"/api/meshes/{ident}"
    return MeshInfo(id=ident, vertex_count=vertex_count, triangle_count=triangle_count)


@router.get("", summary="The meshes shipped with the lab", response_model=ShippedMeshes)
async def list_shipped_meshes(state: StateDep) -> ShippedMeshes:
    """The shipped meshes by name, with their sizes. Uploads are not listed: an upload's id is for
    whoever uploaded it to share."""
    def rows() -> list[ShippedMesh]:
        out = []
        for name in state.meshes.shipped_names():
            vertex_count, triangle_count = state.meshes.counts(name)
            out.append(ShippedMesh(name=name, vertex_count=vertex_count, triangle_count=triangle_count))
        return out

    data = await run_in_threadpool(rows)
    return ShippedMeshes(data=data, count=len(data))


@router.get(
    "/{name}",
    summary="A mesh's vertices and triangles",
    response_model=MeshData,
    responses={200: {"description": "positions, normals (n, 3), indices (m, 3), colors (n, 4) or null"},
               **responses(404, 429, 503)},
)
async def get_mesh(name: Annotated[str, Path(description="a shipped asset's name (teapot, gem) or an upload's id",
                                             max_length=200)],
                   request: Request, state: StateDep) -> Response:
    """Exactly the arrays the backend's renderers draw for `{"asset": name}`, so the browser draws the same.
    Sent gzip-compressed to a client that accepts it."""
    if not is_mesh_name(name):
        raise ApiError(404, f"no mesh {name!r} (shipped: {', '.join(state.meshes.shipped_names())}; "
                            "or the id of an uploaded mesh)")
    try:  # an upload removed from the shared store (the quota) is gone from every replica, caches or not
        await run_in_threadpool(state.meshes.counts, name)
    except AssetError as exc:
        raise ApiError(404, str(exc)) from None
    body = state.meshes.json_cache.get(name)
    if body is None:
        body = await state.jobs.run(request, MeshJsonJob(name), asset_status=404)
        assert isinstance(body, bytes)
        state.meshes.json_cache.put(name, body)
    headers = {"Cache-Control": "public, max-age=3600", "Vary": "Accept-Encoding"}
    if "gzip" in request.headers.get("accept-encoding", "").lower():
        return Response(body, media_type="application/json", headers={**headers, "Content-Encoding": "gzip"})
    return Response(gzip.decompress(body), media_type="application/json", headers=headers)

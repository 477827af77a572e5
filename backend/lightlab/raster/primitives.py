"""Primitive assembly: the triangles of the frame from the vertices' clip positions, clipped as Mesa
clips them, in window coordinates and snapped to llvmpipe's fixed point (`viewport`, `clipping`).

When no vertex lies outside the view volume (the common case) the viewport transform and the snap
run once per vertex and the triangles gather their corners; otherwise the triangles that cross a
plane are cut (a vertex made by the clipper exists only in its triangle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .clipping import clip_masks, clip_triangles
from .rasterize import signed_area
from .viewport import snap_down, to_window32


@dataclass(frozen=True)
class Primitives:
    """The clipped triangles of a frame, in draw order.

    down    : (t, 3, 3) float32 window x, y (pointing down, as llvmpipe's), z of each vertex
    w       : (t, 3) float32 clip-space w of each vertex (for perspective-correct interpolation)
    fixed   : (t, 3, 2) int64 x, y snapped to 1/256 pixel, in the y-up frame of `rasterize.cover`
    source  : (t,) int64 the original triangle each came from
    weights : (t, 3, 3) float32 weights of each vertex over its original triangle's three (see
              `clipping.ClippedTriangles`), or None when nothing was clipped (the identity)
    pipeline: (t,) bool which triangles went through the draw module's pipeline (`through_pipeline`),
              or None when none did
    """

    down: NDArray[np.float32]
    w: NDArray[np.float32]
    fixed: NDArray[np.int64]
    source: NDArray[np.int64]
    weights: NDArray[np.float32] | None
    pipeline: NDArray[np.bool_] | None = None


def assemble(clip: NDArray[np.float32], corners: NDArray[np.int64], draw: NDArray[np.int64], width: int,
             height: int) -> Primitives:
    """Triangles `corners` (m, 3) int64 over vertices with clip positions `clip` (n, 4) float32; `draw`
    (m,) int64 names the draw call (glDrawElements) each triangle belongs to."""
    window = to_window32(clip, width, height)
    outside = clip_masks(clip) != 0
    if not (np.take(outside, corners).any() if len(corners) < len(clip) // 2 else outside.any()):
        fixed = snap_down(window.down, height)
        return Primitives(np.take(window.down, corners, axis=0), np.take(window.w, corners),
                          np.take(fixed, corners, axis=0), np.arange(len(corners), dtype=np.int64), None)
    clipped = clip_triangles(np.take(clip, corners, axis=0), np.take(window.down, corners, axis=0), width, height)
    pipeline = through_pipeline(corners, draw, outside)
    return Primitives(clipped.down, clipped.clip[..., 3], snap_down(clipped.down, height), clipped.source,
                      clipped.weights, pipeline[clipped.source])


def through_pipeline(corners: NDArray[np.int64], draw: NDArray[np.int64], outside: NDArray[np.bool_]) -> (
        NDArray[np.bool_]):
    """Which triangles (m,) bool Mesa sends through the draw module's pipeline (clipper, then its own
    culling), given the vertices outside the view volume `outside` (n,) bool: llvmpipe's vertex path
    emits a chunk of a draw straight to the rasterizer unless a vertex of the chunk lies outside, and
    then the whole chunk goes through the pipeline. Here a chunk is the whole draw call."""
    hit = np.take(outside, corners).any(axis=1)
    draws_hit = np.zeros(int(draw.max()) + 1 if len(draw) else 0, dtype=np.bool_)
    draws_hit[draw[hit]] = True
    pipeline: NDArray[np.bool_] = draws_hit[draw]
    return pipeline


def draw_module_culled(prims: Primitives, front_face: str, cull_face: str) -> NDArray[np.bool_] | None:
    """The triangles (t,) bool the draw module's cull stage (draw_pipe_cull.c) removes before llvmpipe
    sees them, or None where it removes none: for triangles that went through the pipeline, with
    cull_face set, the sign of a float32 determinant of the unsnapped y-down window coordinates
    (e = v0 - v2, f = v1 - v2, det = ex fy - ey fx; det < 0 is counter-clockwise on the screen; det = 0
    counts as back). llvmpipe then culls again with the snapped area (`facing`), so a triangle is drawn
    only if both keep it; they disagree on slivers thinner than the snap."""
    if prims.pipeline is None or cull_face == "none":
        return None
    v0, v1, v2 = prims.down[:, 0], prims.down[:, 1], prims.down[:, 2]
    ex, ey = v0[:, 0] - v2[:, 0], v0[:, 1] - v2[:, 1]
    fx, fy = v1[:, 0] - v2[:, 0], v1[:, 1] - v2[:, 1]
    det = ex * fy - ey * fx
    front = ((det < 0) == (front_face == "ccw")) & (det != 0)
    culled = {"back": ~front, "front": front, "front_and_back": np.ones(len(det), dtype=np.bool_)}[cull_face]
    result: NDArray[np.bool_] = prims.pipeline & culled
    return result


def facing(fixed: NDArray[np.int64], front_face: str) -> NDArray[np.bool_]:
    """Which triangles face the viewer, (t,) bool: the sign of the snapped area (y up, > 0
    counter-clockwise) read with glFrontFace, as llvmpipe's setup decides it (also for two-sided
    lighting: llvmpipe takes that state away from the draw module and picks the side itself). A
    triangle of zero area faces neither way, and covers nothing."""
    area = signed_area(fixed)
    front: NDArray[np.bool_] = (area > 0) if front_face == "ccw" else (area < 0)
    return front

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


# draw_pt_vsplit.c: an indexed draw is fetched in segments of at most 1024 indices, trimmed to whole
# triangles (1023 indices, 341 triangles); a draw of at most 1024 indices whose index range is no
# wider than its count is fetched at once, as the whole range of vertices.
SEGMENT_TRIANGLES = 341
_WHOLE_DRAW_INDICES = 1024


def through_pipeline(corners: NDArray[np.int64], draw: NDArray[np.int64], outside: NDArray[np.bool_]) -> (
        NDArray[np.bool_]):
    """Which triangles (m,) bool Mesa sends through the draw module's pipeline (its clipper, then its
    own culling) rather than straight to llvmpipe's setup: a chunk of a draw goes through it when any
    vertex the chunk fetches lies outside the view volume (`outside` (n,) bool), and then all of the
    chunk's triangles do, clipped or not. A chunk is a segment of 341 triangles of one draw call
    (`draw` (m,) int64, each draw's triangles contiguous), or the whole draw where it is fetched at
    once (then every vertex of its index range counts, used or not). Measured on Mesa 22.3 with
    draws of slivers whose two culls disagree (corpus scene 84 shows it); the vertex layout
    (lighting, two-sided, separate specular) does not change it."""
    m = len(corners)
    if m == 0:
        return np.zeros(0, dtype=np.bool_)
    start = np.flatnonzero(np.r_[True, draw[1:] != draw[:-1]])  # each draw's first triangle
    triangles = np.diff(np.r_[start, m])
    of_draw = np.repeat(np.arange(len(start)), triangles)
    lowest = np.minimum.reduceat(corners.min(axis=1), start)
    highest = np.maximum.reduceat(corners.max(axis=1), start)
    whole = (3 * triangles <= _WHOLE_DRAW_INDICES) & (highest - lowest <= 3 * triangles - 1)
    outside_before = np.r_[0, np.cumsum(outside, dtype=np.int64)]
    range_hit = outside_before[highest + 1] - outside_before[lowest] > 0
    segments = (triangles - 1) // SEGMENT_TRIANGLES + 1
    segment = np.r_[0, np.cumsum(segments)[:-1]][of_draw] + (np.arange(m) - start[of_draw]) // SEGMENT_TRIANGLES
    segment_hit = np.zeros(int(segments.sum()), dtype=np.bool_)
    segment_hit[segment[np.take(outside, corners).any(axis=1)]] = True
    pipeline: NDArray[np.bool_] = np.where(whole[of_draw], range_hit[of_draw], segment_hit[segment])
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

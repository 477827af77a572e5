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
    """

    down: NDArray[np.float32]
    w: NDArray[np.float32]
    fixed: NDArray[np.int64]
    source: NDArray[np.int64]
    weights: NDArray[np.float32] | None


def assemble(clip: NDArray[np.float32], corners: NDArray[np.int64], width: int, height: int) -> Primitives:
    """Triangles `corners` (m, 3) int64 over vertices with clip positions `clip` (n, 4) float32."""
    window = to_window32(clip, width, height)
    if not clip_masks(clip[np.unique(corners)] if len(corners) < len(clip) // 2 else clip).any():
        fixed = snap_down(window.down, height)
        return Primitives(np.take(window.down, corners, axis=0), np.take(window.w, corners),
                          np.take(fixed, corners, axis=0), np.arange(len(corners), dtype=np.int64), None)
    clipped = clip_triangles(np.take(clip, corners, axis=0), np.take(window.down, corners, axis=0), width, height)
    return Primitives(clipped.down, clipped.clip[..., 3], snap_down(clipped.down, height), clipped.source,
                      clipped.weights)


def facing(fixed: NDArray[np.int64], front_face: str) -> NDArray[np.bool_]:
    """Which triangles face the viewer, (t,) bool: the sign of the snapped area (y up, > 0
    counter-clockwise) read with glFrontFace, as llvmpipe's setup decides it (also for two-sided
    lighting: llvmpipe takes that state away from the draw module and picks the side itself). A
    triangle of zero area faces neither way, and covers nothing."""
    area = signed_area(fixed)
    front: NDArray[np.bool_] = (area > 0) if front_face == "ccw" else (area < 0)
    return front

"""Clipping as Mesa's draw module does it (draw_pipe_clip.c), in float32.

Mesa clips against all six planes of the view volume, not only near and far: llvmpipe's vertex path
marks x and y against the viewport itself (draw_llvm.c generate_clipmask). A triangle with every
vertex inside passes untouched, one with all three outside the same plane is dropped, and any other
is cut plane by plane (in the order of the mask bits) into a convex polygon, drawn as the fan
(v[i-1], v[i], v[0]). The pixels covered are those of the part inside the view volume either way,
but the new vertices change the depth and color planes, so the reference cuts where Mesa cuts:
the same float32 distances, the same choice of which end the interpolation starts from, the same
interpolation out + t (in - out), and the new vertex's viewport transform in C float.

Each vertex also carries its weights over the original triangle's three vertices, so that colors,
eye positions and normals are interpolated from the original vertices later, as the clipper's own
interpolation of them would.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .viewport import to_window32_c

F32 = np.float32
# The planes of the mask bits 1, 2, 4, 8, 16, 32: x <= w, x >= -w, y <= w, y >= -w, z >= -w (near),
# z <= w (far); a point is inside plane k where dot(plane_k, clip) >= 0.
PLANES = np.array([[-1, 0, 0, 1], [1, 0, 0, 1], [0, -1, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1], [0, 0, -1, 1]], F32)
_MAX_VERTICES = 3 + len(PLANES)  # each plane cut adds at most one vertex to a convex polygon


def clip_masks(clip: NDArray[np.float32]) -> NDArray[np.int64]:
    """generate_clipmask's bits of clip positions (..., 4) float32: 1 x > w, 2 x + w < 0, 4 y > w,
    8 y + w < 0, 16 z + w < 0, 32 z > w."""
    x, y, z, w = (clip[..., k] for k in range(4))
    tests = (x > w, (x + w) < 0, y > w, (y + w) < 0, (z + w) < 0, z > w)
    mask = np.zeros(clip.shape[:-1], dtype=np.int64)
    for bit, outside in enumerate(tests):
        mask |= outside.astype(np.int64) << bit
    return mask


@dataclass(frozen=True)
class ClippedTriangles:
    """Triangles after clipping, in draw order.

    clip    : (t, 3, 4) float32 clip positions
    down    : (t, 3, 3) float32 window x, y (down), z
    weights : (t, 3, 3) float32, weights[t, i, k] = weight of original vertex k in vertex i
    source  : (t,) int64 the original triangle each came from
    """

    clip: NDArray[np.float32]
    down: NDArray[np.float32]
    weights: NDArray[np.float32]
    source: NDArray[np.int64]


def clip_triangles(clip: NDArray[np.float32], down: NDArray[np.float32], width: int,
                   height: int) -> ClippedTriangles:
    """Clip triangles with corner clip positions `clip` (m, 3, 4) float32 and window coordinates `down`
    (m, 3, 3) float32 (the vertex path's, kept by every vertex the clipper does not make)."""
    masks = clip_masks(clip)
    either = masks[:, 0] | masks[:, 1] | masks[:, 2]
    every = masks[:, 0] & masks[:, 1] & masks[:, 2]
    whole = np.flatnonzero(either == 0)
    cut = np.flatnonzero((either != 0) & (every == 0))
    identity = np.broadcast_to(np.eye(3, dtype=F32), (len(whole), 3, 3))
    parts = [(whole, np.zeros(len(whole), dtype=np.int64), clip[whole], down[whole], identity)]
    if len(cut):
        parts += _clip_polygons(cut, clip[cut], down[cut], either[cut], width, height)
    source = np.concatenate([p[0] for p in parts])
    order = np.lexsort((np.concatenate([p[1] for p in parts]), source))  # back into draw order
    return ClippedTriangles(
        clip=np.concatenate([p[2] for p in parts])[order],
        down=np.concatenate([p[3] for p in parts])[order],
        weights=np.concatenate([p[4] for p in parts])[order],
        source=source[order],
    )


_Part = tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]]


def _clip_polygons(source: NDArray[np.int64], clip: NDArray[np.float32], down: NDArray[np.float32],
                   mask: NDArray[np.int64], width: int, height: int) -> list[_Part]:
    """do_clip_tri and emit_poly for h triangles at once: the polygons live in (h, _MAX_VERTICES, ...)
    arrays with `count` (h,) vertices each. Returns the fan triangles as (source, fan index, clip,
    down, weights) groups."""
    h = len(source)
    rows = np.arange(h)
    P = np.zeros((h, _MAX_VERTICES, 4), F32)  # clip positions
    D = np.zeros((h, _MAX_VERTICES, 3), F32)  # window coordinates
    B = np.zeros((h, _MAX_VERTICES, 3), F32)  # weights over the original vertices
    P[:, :3], D[:, :3], B[:, :3] = clip, down, np.eye(3, dtype=F32)
    count = np.full(h, 3, dtype=np.int64)
    for k, plane in enumerate(PLANES):
        active = ((mask >> k) & 1).astype(bool) & (count >= 3)
        if not active.any():
            continue
        dist = ((P[..., 0] * plane[0] + P[..., 1] * plane[1]) + P[..., 2] * plane[2]) + P[..., 3] * plane[3]
        outP, outD, outB = np.zeros_like(P), np.zeros_like(D), np.zeros_like(B)
        out_count = np.zeros(h, dtype=np.int64)
        prev = np.zeros(h, dtype=np.int64)
        for i in range(1, _MAX_VERTICES + 1):
            live = active & (i <= count)
            if not live.any():
                break
            cur = np.where(i == count, 0, np.minimum(i, _MAX_VERTICES - 1))  # the polygon closes on vertex 0
            d_prev, d_cur = dist[rows, prev], dist[rows, cur]
            prev_inside = d_prev >= 0
            keep = live & prev_inside  # an inside vertex stays
            r = rows[keep]
            outP[r, out_count[keep]] = P[r, prev[keep]]
            outD[r, out_count[keep]] = D[r, prev[keep]]
            outB[r, out_count[keep]] = B[r, prev[keep]]
            out_count += keep
            crossing = live & np.where(prev_inside, d_cur < 0, ~(d_cur < 0))
            if crossing.any():
                r = rows[crossing]
                a, b = d_prev[crossing], d_cur[crossing]
                denominator = b - a
                # From the current vertex when it lies nearer the plane than the previous one, else from
                # the previous one (going out: -dp < dp_prev; coming in: not -dp_prev < dp).
                from_cur = np.where(b < 0, -b < a, ~(-a < b))
                t = np.where(from_cur, b / denominator, -a / denominator).astype(F32)
                first = np.where(from_cur, cur[crossing], prev[crossing])
                second = np.where(from_cur, prev[crossing], cur[crossing])
                new_clip = P[r, first] + t[:, None] * (P[r, second] - P[r, first])
                new_weights = B[r, first] + t[:, None] * (B[r, second] - B[r, first])
                outP[r, out_count[crossing]] = new_clip
                outD[r, out_count[crossing]] = to_window32_c(new_clip, width, height).down
                outB[r, out_count[crossing]] = new_weights
                out_count += crossing
            prev = np.where(live, cur, prev)
        sel = active[:, None, None]
        P, D, B = np.where(sel, outP, P), np.where(sel, outD, D), np.where(sel, outB, B)
        count = np.where(active, out_count, count)
    parts: list[_Part] = []
    for i in range(2, _MAX_VERTICES):  # emit_poly: (v[i-1], v[i], v[0])
        r = np.flatnonzero(count > i)
        if len(r):
            fan = np.array([i - 1, i, 0])
            parts.append((source[r], np.full(len(r), i, dtype=np.int64),
                          P[r[:, None], fan], D[r[:, None], fan], B[r[:, None], fan]))
    return parts

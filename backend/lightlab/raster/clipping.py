"""Clip-space clipping against the near (z >= -w) and far (z <= w) planes.

Only near and far are clipped: x and y beyond the viewport are handled by the rasterizer's
bounding box (the "guard band" of a real rasterizer), which draws the same pixels. Clipping is
vectorized per plane over all triangles: a triangle keeps 3, 1 or 2 sub-triangles by how many of
its vertices are inside. Each clipped vertex remembers its weights over the original triangle's
three vertices, so every attribute (colors, eye positions, normals) is interpolated from the
original vertices later, exactly as the clipper's linear interpolation in clip space would.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class ClippedTriangles:
    """Triangles after clipping, in draw order.

    clip    : (t, 3, 4) float64 clip-space positions
    weights : (t, 3, 3) float64, weights[t, i, k] = weight of original vertex k in clipped vertex i
    source  : (t,) int64 index of the original triangle each came from
    """

    clip: NDArray[np.float64]
    weights: NDArray[np.float64]
    source: NDArray[np.int64]


def _rotate(a: NDArray[np.float64], first: NDArray[np.int64]) -> NDArray[np.float64]:
    """Reorder the vertices of each triangle cyclically so vertex `first` comes first: (t, 3, ...)."""
    order = (first[:, None] + np.arange(3)[None, :]) % 3
    return np.take_along_axis(a, order.reshape(order.shape + (1,) * (a.ndim - 2)), axis=1)


def _lerp(a: NDArray[np.float64], b: NDArray[np.float64], t: NDArray[np.float64]) -> NDArray[np.float64]:
    return a + t[:, None] * (b - a)


def _clip_plane(tris: ClippedTriangles, plane: NDArray[np.float64]) -> ClippedTriangles:
    """Keep the part of each triangle where dot(plane, clip) >= 0. `plane`: (4,) float64."""
    dist = tris.clip @ plane  # (t, 3)
    inside = dist >= 0
    count = inside.sum(axis=1)
    parts_clip = [tris.clip[count == 3]]
    parts_w = [tris.weights[count == 3]]
    parts_src = [tris.source[count == 3]]
    parts_sub = [np.zeros(int((count == 3).sum()), dtype=np.int64)]

    one = count == 1  # the inside vertex I and two intersections
    if one.any():
        first = np.argmax(inside[one], axis=1)
        c, w, d = (_rotate(x, first) for x in (tris.clip[one], tris.weights[one], dist[one][:, :, None]))
        d = d[:, :, 0]
        t1 = d[:, 0] / (d[:, 0] - d[:, 1])
        t2 = d[:, 0] / (d[:, 0] - d[:, 2])
        parts_clip.append(np.stack([c[:, 0], _lerp(c[:, 0], c[:, 1], t1), _lerp(c[:, 0], c[:, 2], t2)], 1))
        parts_w.append(np.stack([w[:, 0], _lerp(w[:, 0], w[:, 1], t1), _lerp(w[:, 0], w[:, 2], t2)], 1))
        parts_src.append(tris.source[one])
        parts_sub.append(np.zeros(int(one.sum()), dtype=np.int64))

    two = count == 2  # the outside vertex O is cut off, leaving a quad split in two
    if two.any():
        first = np.argmin(inside[two], axis=1)
        c, w, d = (_rotate(x, first) for x in (tris.clip[two], tris.weights[two], dist[two][:, :, None]))
        d = d[:, :, 0]
        t1 = d[:, 1] / (d[:, 1] - d[:, 0])  # from I1 toward O
        t2 = d[:, 2] / (d[:, 2] - d[:, 0])  # from I2 toward O
        x1c, x2c = _lerp(c[:, 1], c[:, 0], t1), _lerp(c[:, 2], c[:, 0], t2)
        x1w, x2w = _lerp(w[:, 1], w[:, 0], t1), _lerp(w[:, 2], w[:, 0], t2)
        src = tris.source[two]
        parts_clip += [np.stack([x1c, c[:, 1], c[:, 2]], 1), np.stack([x1c, c[:, 2], x2c], 1)]
        parts_w += [np.stack([x1w, w[:, 1], w[:, 2]], 1), np.stack([x1w, w[:, 2], x2w], 1)]
        parts_src += [src, src]
        parts_sub += [np.ones(len(src), dtype=np.int64), np.full(len(src), 2, dtype=np.int64)]

    source = np.concatenate(parts_src)
    order = np.lexsort((np.concatenate(parts_sub), source))  # back into draw order
    return ClippedTriangles(
        clip=np.concatenate(parts_clip)[order],
        weights=np.concatenate(parts_w)[order],
        source=source[order],
    )


NEAR_PLANE = np.array([0.0, 0.0, 1.0, 1.0])  # z + w >= 0
FAR_PLANE = np.array([0.0, 0.0, -1.0, 1.0])  # w - z >= 0


def clip_near_far(clip: NDArray[np.float64]) -> ClippedTriangles:
    """Clip triangles `(m, 3, 4) float64` (clip space) against the near and far planes."""
    m = len(clip)
    tris = ClippedTriangles(
        clip=clip,
        weights=np.broadcast_to(np.eye(3), (m, 3, 3)).copy(),
        source=np.arange(m, dtype=np.int64),
    )
    dist = clip @ NEAR_PLANE, clip @ FAR_PLANE
    if np.all(dist[0] >= 0) and np.all(dist[1] >= 0):
        return tris  # the common case: nothing to clip
    return _clip_plane(_clip_plane(tris, NEAR_PLANE), FAR_PLANE)

"""Coverage: which pixel centers each triangle covers, under the fill rule llvmpipe uses.

Window coordinates are snapped to 1/256 pixel (round half to even) as llvmpipe's fixed-point
setup does; coverage is decided with exact int64 edge functions at pixel centers (x + 0.5, y + 0.5).
A center exactly on an edge belongs to the triangle for which that edge is a *left* edge (the
interior on its +x side) or a *bottom* edge (horizontal, interior above it in y-up window
coordinates); in the top-down image that is the usual top-left rule.

Triangles are binned by the power-of-two size of their pixel bounding box and each bin is tested
at once over a `(triangles, height, width)` grid, in chunks that bound memory.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

SUBPIXEL = 256  # llvmpipe's FIXED_ONE: 8 bits of subpixel precision
_HALF = SUBPIXEL // 2
_CHUNK = 1 << 21  # candidate pixels evaluated at once


@dataclass(frozen=True)
class Window:
    """Triangles in window coordinates (y up, pixel centers at half-integers).

    xyz : (t, 3, 3) float64 x_w, y_w, z_w per vertex
    w   : (t, 3) float64 clip-space w per vertex (for perspective-correct interpolation)
    """

    xyz: NDArray[np.float64]
    w: NDArray[np.float64]


def to_window(clip: NDArray[np.float64], width: int, height: int) -> Window:
    """Perspective divide and viewport transform of clip positions `(t, 3, 4) float64`."""
    w = clip[..., 3]
    ndc = clip[..., :3] / w[..., None]
    xyz = np.empty_like(ndc)
    xyz[..., 0] = (ndc[..., 0] + 1.0) * (width / 2.0)
    xyz[..., 1] = (ndc[..., 1] + 1.0) * (height / 2.0)
    xyz[..., 2] = (ndc[..., 2] + 1.0) / 2.0
    return Window(xyz=xyz, w=w)


def snap(xy: NDArray[np.float64]) -> NDArray[np.int64]:
    """Window x, y to llvmpipe's fixed point (1/256 pixel, ties to even): same shape, int64."""
    return np.rint(xy * SUBPIXEL).astype(np.int64)


def signed_area(fixed: NDArray[np.int64]) -> NDArray[np.int64]:
    """Twice the signed area of snapped triangles `(t, 3, 2) int64`, > 0 when counter-clockwise
    in y-up window coordinates: (t,) int64."""
    x, y = fixed[..., 0], fixed[..., 1]
    return (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])


@dataclass(frozen=True)
class Fragments:
    """The pixels covered by each triangle.

    triangle : (f,) int64 index of the covering triangle
    x, y     : (f,) int64 pixel column and row (row 0 at the bottom, as in GL window coordinates)
    """

    triangle: NDArray[np.int64]
    x: NDArray[np.int64]
    y: NDArray[np.int64]


def _ceil_pow2(n: NDArray[np.int64]) -> NDArray[np.int64]:
    return np.left_shift(1, np.ceil(np.log2(np.maximum(n, 1))).astype(np.int64))


def cover(fixed: NDArray[np.int64], width: int, height: int) -> Fragments:
    """Pixel centers covered by each snapped triangle `(t, 3, 2) int64`; degenerate ones cover none."""
    area = signed_area(fixed)
    ccw = np.where((area < 0)[:, None, None], fixed[:, [0, 2, 1]], fixed)  # orient every triangle counter-clockwise
    keep = np.nonzero(area != 0)[0]
    v = ccw[keep]
    X, Y = v[..., 0], v[..., 1]
    # Edge i runs from vertex i to vertex i+1; the interior is on its left (E > 0).
    dx = np.roll(X, -1, axis=1) - X
    dy = np.roll(Y, -1, axis=1) - Y
    c = dy * X - dx * Y
    owns = (dy < 0) | ((dy == 0) & (dx > 0))  # left edge, or bottom edge: centers on it are inside
    bias = owns.astype(np.int64)  # E + 1 > 0 <=> E >= 0 for an owning edge

    x0 = np.clip(-((-(X.min(axis=1) - _HALF)) // SUBPIXEL), 0, width)
    x1 = np.clip((X.max(axis=1) - _HALF) // SUBPIXEL, -1, width - 1)
    y0 = np.clip(-((-(Y.min(axis=1) - _HALF)) // SUBPIXEL), 0, height)
    y1 = np.clip((Y.max(axis=1) - _HALF) // SUBPIXEL, -1, height - 1)
    bw, bh = x1 - x0 + 1, y1 - y0 + 1
    visible = (bw > 0) & (bh > 0)
    bin_w, bin_h = _ceil_pow2(bw), _ceil_pow2(bh)

    tri_parts, x_parts, y_parts = [], [], []
    keys = np.stack([bin_w, bin_h], axis=1)[visible]
    members = np.nonzero(visible)[0]
    for (gw, gh) in np.unique(keys, axis=0):
        group = members[(keys[:, 0] == gw) & (keys[:, 1] == gh)]
        per_chunk = max(1, _CHUNK // int(gw * gh))
        for start in range(0, len(group), per_chunk):
            g = group[start:start + per_chunk]
            px = x0[g, None] + np.arange(gw)[None, :]  # (n, gw)
            py = y0[g, None] + np.arange(gh)[None, :]  # (n, gh)
            cx = (px * SUBPIXEL + _HALF)[:, None, :]  # (n, 1, gw) sample positions, fixed point
            cy = (py * SUBPIXEL + _HALF)[:, :, None]  # (n, gh, 1)
            inside = (px <= x1[g, None])[:, None, :] & (py <= y1[g, None])[:, :, None]
            for e in range(3):
                edge = dx[g, e, None, None] * cy - dy[g, e, None, None] * cx + c[g, e, None, None]
                inside &= edge + bias[g, e, None, None] > 0
            t, iy, ix = np.nonzero(inside)
            tri_parts.append(keep[g[t]])
            x_parts.append(px[t, ix])
            y_parts.append(py[t, iy])
    if not tri_parts:
        empty = np.zeros(0, dtype=np.int64)
        return Fragments(empty, empty, empty)
    return Fragments(np.concatenate(tri_parts), np.concatenate(x_parts), np.concatenate(y_parts))


def barycentrics(xy: NDArray[np.float64], frags: Fragments) -> NDArray[np.float64]:
    """Screen-space barycentric coordinates of each fragment's pixel center in its triangle.

    xy : (t, 3, 2) float64 unsnapped window x, y (attributes are interpolated from the float
         positions, as llvmpipe's setup does); returns (f, 3) float64 summing to 1.
    """
    v = xy[frags.triangle]  # (f, 3, 2)
    p = np.stack([frags.x + 0.5, frags.y + 0.5], axis=-1)[:, None, :]  # (f, 1, 2)
    a, b = np.roll(v, -1, axis=1), np.roll(v, -2, axis=1)  # the edge opposite each vertex
    e = (b[..., 0] - a[..., 0]) * (p[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (p[..., 0] - a[..., 0])
    total = e.sum(axis=1, keepdims=True)
    bary: NDArray[np.float64] = np.divide(e, total, out=np.full_like(e, 1.0 / 3.0), where=total != 0)
    return bary


def perspective_weights(bary: NDArray[np.float64], w: NDArray[np.float64]) -> NDArray[np.float64]:
    """Perspective-correct weights (f, 3) from screen barycentrics (f, 3) and vertex w (f, 3)."""
    q: NDArray[np.float64] = bary / w
    weights: NDArray[np.float64] = q / q.sum(axis=1, keepdims=True)
    return weights

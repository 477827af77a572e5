"""Coverage: which pixel centers each triangle covers, under the fill rule llvmpipe uses.

Window coordinates are snapped to 1/256 pixel (round half to even) as llvmpipe's fixed-point
setup does; coverage is decided with exact int64 edge functions at pixel centers (x + 0.5, y + 0.5).
A center exactly on an edge belongs to the triangle for which that edge is a *left* edge (the
interior on its +x side) or a *bottom* edge (horizontal, interior above it in y-up window
coordinates). That is what Mesa's llvmpipe does (measured); the spec says "top-left rule",
which is this rule read in the y-down coordinates of the buffer's memory (row 0 = y_w 0). Seen in
the image, whose row 0 is the top, the owned edges are the left and the bottom ones.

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
    members = np.nonzero(visible)[0]
    # Group the visible triangles by bin (log2 width, log2 height) with one sort.
    key = (np.log2(bin_w[members]).astype(np.int64) << 8) | np.log2(bin_h[members]).astype(np.int64)
    by_bin = np.argsort(key, kind="stable")
    members, key = members[by_bin], key[by_bin]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]]) if len(key) else np.zeros(0, dtype=np.int64)
    stops = np.append(starts[1:], len(key)) if len(key) else starts
    for start, stop in zip(starts, stops, strict=True):
        group = members[start:stop]
        gw, gh = int(bin_w[group[0]]), int(bin_h[group[0]])
        per_chunk = max(1, _CHUNK // (gw * gh))
        for chunk_start in range(0, len(group), per_chunk):
            g = group[chunk_start:chunk_start + per_chunk]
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


def barycentric_planes(xy: NDArray[np.float64]) -> NDArray[np.float64]:
    """The screen-space barycentric coordinates of each triangle as linear functions of (x, y).

    xy : (t, 3, 2) float64 unsnapped window x, y (attributes are interpolated from the float
         positions, as llvmpipe's setup does)
    Returns (t, 3, 3) float64: row i holds (a, b, c) with lambda_i(x, y) = a*x + b*y + c.
    """
    a, b = np.roll(xy, -1, axis=1), np.roll(xy, -2, axis=1)  # the edge opposite each vertex
    ex, ey = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    # lambda_i is the edge function of the opposite edge, (b - a) x (p - a), over twice the area.
    coef = np.stack([-ey, ex, ey * a[..., 0] - ex * a[..., 1]], axis=-1)  # (t, 3, 3)
    area2 = (xy[:, 1, 0] - xy[:, 0, 0]) * (xy[:, 2, 1] - xy[:, 0, 1]) \
        - (xy[:, 2, 0] - xy[:, 0, 0]) * (xy[:, 1, 1] - xy[:, 0, 1])
    safe = np.where(area2 == 0, 1.0, area2)
    planes: NDArray[np.float64] = coef / safe[:, None, None]
    return planes


def linear_plane(planes: NDArray[np.float64], values: NDArray[np.float64]) -> NDArray[np.float64]:
    """(t, 3) float64 (a, b, c) of the screen-linear function equal to `values` (t, 3) at the
    vertices, e.g. window depth: value(x, y) = a*x + b*y + c."""
    plane: NDArray[np.float64] = np.einsum("ti,tik->tk", values, planes)
    return plane


def at_centers(plane: NDArray[np.float64], frags: Fragments, which: NDArray[np.int64] | slice = slice(None)) -> (
        NDArray[np.float64]):
    """A plane `(t, ..., 3)` evaluated at the pixel centers of the fragments `which`: (f, ...)."""
    p = plane[frags.triangle[which]]
    x = (frags.x[which] + 0.5).reshape((-1,) + (1,) * (p.ndim - 2))
    y = (frags.y[which] + 0.5).reshape((-1,) + (1,) * (p.ndim - 2))
    value: NDArray[np.float64] = p[..., 0] * x + p[..., 1] * y + p[..., 2]
    return value


def barycentrics(xy: NDArray[np.float64], frags: Fragments) -> NDArray[np.float64]:
    """Screen-space barycentric coordinates (f, 3) of each fragment's pixel center in its
    triangle, from the unsnapped window x, y `(t, 3, 2) float64`."""
    return at_centers(barycentric_planes(xy), frags)


def perspective_weights(bary: NDArray[np.float64], w: NDArray[np.float64]) -> NDArray[np.float64]:
    """Perspective-correct weights (f, 3) from screen barycentrics (f, 3) and vertex w (f, 3)."""
    q: NDArray[np.float64] = bary / w
    weights: NDArray[np.float64] = q / q.sum(axis=1, keepdims=True)
    return weights

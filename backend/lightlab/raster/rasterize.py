"""Coverage: which pixel centers each triangle covers, under the fill rule llvmpipe uses.

Window coordinates are snapped to 1/256 pixel (round half to even) as llvmpipe's fixed-point
setup does; coverage is decided with exact int64 edge functions at pixel centers (x + 0.5, y + 0.5).
A center exactly on an edge belongs to the triangle for which that edge is a *left* edge (the
interior on its +x side) or a *bottom* edge (horizontal, interior above it in y-up window
coordinates). That is what Mesa's llvmpipe does (measured); the spec says "top-left rule",
which is this rule read in the y-down coordinates of the buffer's memory (row 0 = y_w 0). Seen in
the image, whose row 0 is the top, the owned edges are the left and the bottom ones.

Each triangle is walked row by row over its pixel bounding box: on a row, each edge function is
linear in x, so solving it exactly in integers gives the covered span [left, right] of the row
without testing every candidate pixel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

SUBPIXEL = 256  # llvmpipe's FIXED_ONE: 8 bits of subpixel precision
_HALF = SUBPIXEL // 2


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


def _ceil_offset(num: NDArray[np.int64], den: NDArray[np.int64], ceil: NDArray[np.bool_]) -> NDArray[np.int64]:
    """`num` (int64, any shape) offset so that `(num + n) // den` is the exact ceil((num + n) / den)
    where `ceil` is true (the floor where it is false), for any integer n and den != 0."""
    # ceil(a / b) = floor((a + b - 1) / b) for b > 0 and floor((a + b + 1) / b) for b < 0.
    adjusted: NDArray[np.int64] = num + np.where(ceil, den - np.sign(den), 0)
    return adjusted


def cover(fixed: NDArray[np.int64], width: int, height: int) -> Fragments:
    """Pixel centers covered by each snapped triangle `(t, 3, 2) int64`; degenerate ones cover none.

    Fragments come triangle by triangle, each triangle's bottom row first and each row left to right.
    """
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

    # Edge i holds the centers (cx, cy) with E = dx*cy - dy*cx + c > -owns, i.e. (all integers)
    # dy*cx <= rhs = dx*cy + c + owns - 1. With cx = 256*px + 128 that bounds the pixel column
    # exactly: px <= floor(num / den) for dy > 0 (a right bound), px >= ceil(num / den) for dy < 0
    # (a left bound), num = rhs - 128*dy, den = 256*dy. A horizontal edge (dy = 0) bounds the row
    # instead: dx*cy >= -(c + owns - 1), with cy = 256*py + 128 likewise.
    const = c + owns - 1 - _HALF * dy  # (k, 3): num = dx*cy + const
    horizontal = dy == 0
    h_num = -(c + owns - 1) - _HALF * dx  # (k, 3): dx > 0: py >= ceil(h_num / (256 dx)), dx < 0: py <= floor
    h_den = np.where(horizontal, SUBPIXEL * dx, 1)
    h_q = _ceil_offset(h_num, h_den, dx > 0) // h_den
    x0 = np.clip(-((-(X.min(axis=1) - _HALF)) // SUBPIXEL), 0, width)
    x1 = np.clip((X.max(axis=1) - _HALF) // SUBPIXEL, -1, width - 1)
    y0 = np.clip(-((-(Y.min(axis=1) - _HALF)) // SUBPIXEL), 0, height)
    y1 = np.clip((Y.max(axis=1) - _HALF) // SUBPIXEL, -1, height - 1)
    y0 = np.maximum(y0, np.where(horizontal & (dx > 0), h_q, 0).max(axis=1))
    y1 = np.minimum(y1, np.where(horizontal & (dx < 0), h_q, height).min(axis=1))
    rows_per = np.maximum(y1 - y0 + 1, 0) * (x1 >= x0)  # (k,) rows of each triangle to walk

    # Every triangle has one or two left-bounding and one or two right-bounding edges; each gets
    # two slots of each kind (an edge in both when it is the only one), so that every row computes
    # the same four bounds. Slot columns are contiguous (k,) arrays.
    rank = np.argsort(np.sign(dy), axis=1, kind="stable")  # (k, 3): edges by dy < 0, = 0, > 0
    n_left = (dy < 0).sum(axis=1)
    rows_k = np.arange(len(keep))
    slots = [rank[:, 0], rank[rows_k, n_left - 1], rank[:, 2], rank[rows_k, 1 + (dy[rows_k, rank[:, 1]] <= 0)]]

    # One entry per (triangle, row): `r` names the triangle, `py` the row.
    r = np.repeat(rows_k, rows_per)
    first_row = np.cumsum(rows_per) - rows_per
    py = np.arange(len(r)) - np.repeat(first_row - y0, rows_per)
    cy = py * SUBPIXEL + _HALF  # (rows,) sample y, fixed point

    bounds = []
    for s, e in enumerate(slots):
        den_k = SUBPIXEL * dy[rows_k, e]
        const_k = _ceil_offset(const[rows_k, e], den_k, np.full(len(keep), s < 2))
        q = dx[rows_k, e][r] * cy
        q += const_k[r]
        q //= den_k[r]
        bounds.append(q)
    left = np.maximum(np.maximum(bounds[0], bounds[1]), x0[r])
    right = np.minimum(np.minimum(bounds[2], bounds[3]), x1[r])
    count = np.maximum(right - left + 1, 0)  # (rows,) covered pixels of each row

    # Expand the row spans [left, right] into fragments.
    first = np.cumsum(count) - count
    x = np.arange(int(count.sum())) - np.repeat(first - left, count)
    return Fragments(np.repeat(keep[r], count), x, np.repeat(py, count))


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
    tri = frags.triangle[which]
    shape = (-1,) + (1,) * (plane.ndim - 2)
    x = (frags.x[which] + 0.5).reshape(shape)
    y = (frags.y[which] + 0.5).reshape(shape)
    # Each coefficient gathered from its own contiguous (t, ...) column, then a*x + b*y + c in
    # that order, in place.
    a, b, c = (np.ascontiguousarray(plane[..., k]) for k in range(3))
    value: NDArray[np.float64] = np.take(a, tri, axis=0)
    value *= x
    by = np.take(b, tri, axis=0)
    by *= y
    value += by
    value += np.take(c, tri, axis=0)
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

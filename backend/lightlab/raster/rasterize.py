"""Coverage: which pixel centers each triangle covers, under the fill rule llvmpipe uses; and the
perspective-correct weights that interpolate the vertices' values at the covered pixels.

The triangles arrive snapped to 1/256 pixel (`viewport.snap_down`, llvmpipe's fixed point), in y-up
window coordinates; coverage is decided with exact int64 edge functions at pixel centers
(x + 0.5, y + 0.5).
A center exactly on an edge belongs to the triangle for which that edge is a *left* edge (the
interior on its +x side) or a *bottom* edge (horizontal, interior above it in y-up window
coordinates). That is what Mesa's llvmpipe does (measured); texts call it the "top-left rule",
which is this rule read in the y-down coordinates of the buffer's memory (row 0 = y_w 0). Seen in
the image, whose row 0 is the top, the owned edges are the left and the bottom ones.

Each triangle is walked row by row over its pixel bounding box: on a row, each edge function is
linear in x, so solving it exactly in integers gives the covered span [left, right] of the row
without testing every candidate pixel. The rows and the fragments are produced in bounded chunks,
so memory does not grow with the scene's overdraw.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

SUBPIXEL = 256  # llvmpipe's FIXED_ONE: 8 bits of subpixel precision
_HALF = SUBPIXEL // 2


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


def cover(fixed: NDArray[np.int64], width: int, height: int) -> Fragments:
    """Pixel centers covered by each snapped triangle `(t, 3, 2) int64`; degenerate ones cover none.

    Fragments come triangle by triangle, each triangle's bottom row first and each row left to right.
    """
    chunks = list(cover_chunks(fixed, width, height))
    if not chunks:
        empty = np.zeros(0, dtype=np.int64)
        return Fragments(empty, empty, empty)
    return Fragments(*(np.concatenate([getattr(c, k) for c in chunks]) for k in ("triangle", "x", "y")))


# Rows of triangles set up at once, and fragments produced at once, by `cover_chunks`: what bounds the
# rasterizer's memory (about 100 bytes a row and 40 a fragment in flight), whatever the scene.
CHUNK_ROWS = 1 << 19
CHUNK_FRAGMENTS = 1 << 21
# Below this, every number of the row bounds is an integer that float64 holds exactly, so a float
# division floored is the exact integer floor (and four times faster than numpy's int64 `//`).
_EXACT = float(1 << 52)


def _pixel_box(xs: tuple[NDArray[np.int64], ...], ys: tuple[NDArray[np.int64], ...], width: int,
               height: int) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """The first and last pixel column and row (each (t,) int64, within the viewport; first > last
    where none) whose centers (256 p + 128) lie in the bounding box of vertices `xs`, `ys` (3 of (t,))."""
    x_lo = np.clip(-((_HALF - np.minimum(np.minimum(xs[0], xs[1]), xs[2])) // SUBPIXEL), 0, width)
    x_hi = np.clip((np.maximum(np.maximum(xs[0], xs[1]), xs[2]) - _HALF) // SUBPIXEL, -1, width - 1)
    y_lo = np.clip(-((_HALF - np.minimum(np.minimum(ys[0], ys[1]), ys[2])) // SUBPIXEL), 0, height)
    y_hi = np.clip((np.maximum(np.maximum(ys[0], ys[1]), ys[2]) - _HALF) // SUBPIXEL, -1, height - 1)
    return x_lo, x_hi, y_lo, y_hi


def pixel_box(fixed: NDArray[np.int64], width: int, height: int) -> tuple[
        NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """`_pixel_box` of snapped triangles (t, 3, 2) int64: first and last column and row, (t,) each."""
    return _pixel_box(tuple(fixed[:, i, 0] for i in range(3)), tuple(fixed[:, i, 1] for i in range(3)), width, height)


def cover_chunks(fixed: NDArray[np.int64], width: int, height: int, culled: NDArray[np.bool_] | None = None,
                 max_rows: int = CHUNK_ROWS, max_fragments: int = CHUNK_FRAGMENTS) -> Iterator[Fragments]:
    """`cover` in pieces of at most about `max_fragments` fragments, in the same order; the triangles
    `culled` (t,) bool, if given, cover nothing."""
    X = [np.ascontiguousarray(fixed[:, i, 0]) for i in range(3)]
    Y = [np.ascontiguousarray(fixed[:, i, 1]) for i in range(3)]
    area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0])
    keep = np.flatnonzero((area != 0) if culled is None else (area != 0) & ~culled)
    # Every triangle counter-clockwise (y up): a clockwise one swaps its vertices 1 and 2.
    cw = area[keep] < 0
    xs = (X[0][keep], np.where(cw, X[2][keep], X[1][keep]), np.where(cw, X[1][keep], X[2][keep]))
    ys = (Y[0][keep], np.where(cw, Y[2][keep], Y[1][keep]), np.where(cw, Y[1][keep], Y[2][keep]))

    x_lo, x_hi, y_lo, y_hi = _pixel_box(xs, ys, width, height)

    # Edge i runs from vertex i to vertex i+1; the interior is on its left (E > 0). A center on a
    # left edge (dy < 0) or a bottom edge (dy = 0, dx > 0) is inside: E > -owns.
    # Edge i holds the centers (cx, cy) with E = dx*cy - dy*cx + c > -owns, i.e. (all integers)
    # dy*cx <= rhs = dx*cy + c + owns - 1. With cx = 256*px + 128 that bounds the pixel column
    # exactly: px <= floor(num / den) for dy > 0 (a right bound), px >= ceil(num / den) for dy < 0
    # (a left bound), num = dx*cy + c + owns - 1 - 128*dy, den = 256*dy. A horizontal edge bounds
    # the row instead: dx*cy >= -(c + owns - 1), with cy = 256*py + 128 likewise.
    k = len(keep)
    dx = np.empty((3, k), dtype=np.int64)
    dy = np.empty((3, k), dtype=np.int64)
    const = np.empty((3, k), dtype=np.int64)
    for i in range(3):
        j = (i + 1) % 3
        dx[i], dy[i] = xs[j] - xs[i], ys[j] - ys[i]
        c = dy[i] * xs[i] - dx[i] * ys[i]
        owns = (dy[i] < 0) | ((dy[i] == 0) & (dx[i] > 0))
        const[i] = c + owns - 1 - _HALF * dy[i]
        horizontal = dy[i] == 0
        if horizontal.any():
            h_den = np.where(horizontal, SUBPIXEL * dx[i], 1)
            h_num = -(c + owns - 1) - _HALF * dx[i]
            h_q = (h_num + np.where(dx[i] > 0, h_den - np.sign(h_den), 0)) // h_den  # ceil for dx > 0
            y_lo = np.where(horizontal & (dx[i] > 0), np.maximum(y_lo, h_q), y_lo)
            y_hi = np.where(horizontal & (dx[i] < 0), np.minimum(y_hi, h_q), y_hi)

    # Each triangle has one or two left-bounding (dy < 0) and one or two right-bounding (dy > 0)
    # edges; four slots take the first and the last of each kind (the same edge twice when it is
    # alone), so every row computes the same four bounds. Per slot: dx, num's constant, den.
    table = np.empty((12, k), dtype=np.float64)
    column = np.arange(k)
    for s, (of_kind, last, ceil) in enumerate(((dy < 0, False, True), (dy < 0, True, True),
                                                (dy > 0, False, False), (dy > 0, True, False))):
        # The edge of each triangle in this slot, as an index into the flattened (3, k) arrays.
        first, middle, final = (0, 1, 2) if not last else (2, 1, 0)
        pick = np.where(of_kind[first], first, np.where(of_kind[middle], middle, final)) * k + column
        den = SUBPIXEL * np.take(dy, pick)
        table[s] = np.take(dx, pick)
        table[4 + s] = np.take(const, pick) + (den - np.sign(den) if ceil else 0)  # a left bound is a ceil
        table[8 + s] = den
    exact = k == 0 or float(np.abs(table[:8]).max()) * max(SUBPIXEL * height, 1) < _EXACT

    rows_per = np.maximum(y_hi - y_lo + 1, 0) * (x_hi >= x_lo)  # (k,) rows of each triangle to walk
    row_end = np.cumsum(rows_per)
    start = 0
    while start < k:
        # Triangles [start, stop) hold at most `max_rows` rows (at least one triangle).
        stop = max(int(np.searchsorted(row_end, row_end[start] - rows_per[start] + max_rows, "right")), start + 1)
        part = slice(start, stop)
        start = stop
        rows = rows_per[part]
        r = np.repeat(np.arange(len(rows)), rows)
        if not len(r):
            continue
        first_row = np.cumsum(rows) - rows
        py = np.arange(len(r)) - np.repeat(first_row - y_lo[part], rows)
        cy = (py * SUBPIXEL + _HALF).astype(np.float64)  # (rows,) sample y, fixed point
        T = np.repeat(table[:, part], rows, axis=1)
        if exact:
            q = T[0:4] * cy
            q += T[4:8]
            q /= T[8:12]
            np.floor(q, out=q)
            bounds = q.astype(np.int64)
        else:  # coordinates too large for float64's integers: the same bounds in int64
            bounds = (T[0:4].astype(np.int64) * cy.astype(np.int64) + T[4:8].astype(np.int64)) \
                // T[8:12].astype(np.int64)
        # On a row through the triangle the edges bound it exactly (it is convex); the viewport bounds the rest.
        left = np.maximum(np.maximum(bounds[0], bounds[1]), 0)
        right = np.minimum(np.minimum(bounds[2], bounds[3]), width - 1)
        count = np.maximum(right - left + 1, 0)  # (rows,) covered pixels of each row
        yield from _expand(keep[part][r], py, left, count, max_fragments)


def _expand(triangle: NDArray[np.int64], py: NDArray[np.int64], left: NDArray[np.int64],
            count: NDArray[np.int64], max_fragments: int) -> Iterator[Fragments]:
    """The row spans [left, left + count) of rows `py` of `triangle` as fragments, in pieces of at most
    `max_fragments` (or one row, if a row is longer)."""
    end = np.cumsum(count)
    start = 0
    while start < len(count):
        stop = max(int(np.searchsorted(end, end[start] - count[start] + max_fragments, "right")), start + 1)
        c = count[start:stop]
        first = np.cumsum(c) - c
        x = np.arange(int(first[-1] + c[-1])) - np.repeat(first - left[start:stop], c)
        if len(x):
            yield Fragments(np.repeat(triangle[start:stop], c), x, np.repeat(py[start:stop], c))
        start = stop


def barycentric_planes(xy: NDArray[np.float64]) -> NDArray[np.float64]:
    """The screen-space barycentric coordinates of each triangle as linear functions of (x, y).

    xy : (t, 3, 2) float64 unsnapped window x, y (attributes are interpolated from the float
         positions, as llvmpipe's setup does)
    Returns (t, 3, 3) float64: row i holds (a, b, c) with lambda_i(x, y) = a*x + b*y + c.
    """
    x = [np.ascontiguousarray(xy[:, i, 0]) for i in range(3)]
    y = [np.ascontiguousarray(xy[:, i, 1]) for i in range(3)]
    area2 = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0])
    safe = np.where(area2 == 0, 1.0, area2)
    planes = np.empty((len(xy), 3, 3))
    for i in range(3):
        # lambda_i is the edge function of the opposite edge a -> b, (b - a) x (p - a), over twice the area.
        a, b = (i + 1) % 3, (i + 2) % 3
        ex, ey = x[b] - x[a], y[b] - y[a]
        planes[:, i, 0] = -ey / safe
        planes[:, i, 1] = ex / safe
        planes[:, i, 2] = (ey * x[a] - ex * y[a]) / safe
    return planes


def perspective_weights(planes: NDArray[np.float64], w: NDArray[np.float64], triangle: NDArray[np.int64],
                        x: NDArray[np.int64], y: NDArray[np.int64]) -> NDArray[np.float64]:
    """Perspective-correct weights (3, f) over the vertices of each fragment's triangle at its pixel
    center: q_i = lambda_i / w_i with lambda_i = a*x + b*y + c from the barycentric `planes` (t, 3, 3)
    and the vertices' clip w (t, 3) float64, weight_i = q_i / sum q. The fragments are pixels (x, y)
    (f,) int64 of triangles `triangle` (f,) int64 (rows of `planes`). q_i is itself a plane, (a, b, c)
    / w_i, set up once per triangle; component-major (3, f): one gather of each fragment's nine
    coefficients from a contiguous (9, t) table, then each row is one contiguous pass."""
    table = (planes / w[:, :, None]).transpose(2, 1, 0).reshape(9, -1)  # (9, t): a_i / w_i, b_i / w_i, c_i / w_i
    at = np.take(table, triangle, axis=1)
    q = at[0:3] * (x + 0.5)
    q += at[3:6] * (y + 0.5)
    q += at[6:9]
    q /= q.sum(axis=0)
    weights: NDArray[np.float64] = q
    return weights


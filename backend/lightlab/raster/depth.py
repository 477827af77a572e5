"""The depth test: GL_LESS against a 24-bit depth buffer cleared to 1, or painter's order without it.

Both are one scatter over the fragments into one int64 per pixel. With the depth test the value is
`(depth << ORDER_BITS) | order`: its minimum is the nearest fragment, and among equal quantized
depths the earliest drawn (GL_LESS lets a later equal depth fail). A fragment at the cleared depth
itself can never win: it fails GL_LESS against 1.0, and its value is never below the cleared one.
Without the depth test the value is the draw order alone and the largest (the last drawn) wins.
Fragments can come in chunks; the winner does not depend on how they are split.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .rasterize import signed_area

F32 = np.float32

DEPTH_BITS = 24  # a 24-bit depth buffer, as Mesa's OSMesa context has
DEPTH_MAX = (1 << DEPTH_BITS) - 1
ORDER_BITS = 63 - DEPTH_BITS  # draw orders (clipped triangles) below 2^39
_TILE = 8  # pixels a side of the tiles `DepthBuffer.hidden` tests against
_ORDER_MASK = (1 << ORDER_BITS) - 1


@dataclass(frozen=True)
class Visible:
    """What the depth test left at each covered pixel.

    pixel    : (v,) int64 index y * width + x (y up, as the fragments' rows)
    triangle : (v,) int64 the draw order (clipped triangle) of the visible fragment
    depth    : (v,) int64 its stored depth, 0 .. DEPTH_MAX (None without the depth test, which
               stores none)
    """

    pixel: NDArray[np.int64]
    triangle: NDArray[np.int64]
    depth: NDArray[np.int64] | None


class DepthBuffer:
    """One frame's depth test (or painter's order) over `width * height` pixels."""

    def __init__(self, width: int, height: int, depth_test: bool) -> None:
        self.depth_test = depth_test
        self._shape = (height, width)
        self._cleared = DEPTH_MAX << ORDER_BITS if depth_test else -1
        self._best = np.full(width * height, self._cleared, dtype=np.int64)

    def draw(self, pixel: NDArray[np.int64], order: NDArray[np.int64], depth: NDArray[np.int64] | None) -> None:
        """Fragments at `pixel` (f,) int64 of triangles `order` (f,) int64, with stored depths
        `depth` (f,) int64 (only read with the depth test)."""
        if self.depth_test:
            assert depth is not None
            key = depth << ORDER_BITS
            key |= order
            np.minimum.at(self._best, pixel, key)
        else:
            np.maximum.at(self._best, pixel, order)

    def hidden(self, nearest: NDArray[np.int64], box: tuple[NDArray[np.int64], ...]) -> NDArray[np.bool_]:
        """Triangles (t,) bool that cannot show anywhere, by what is drawn so far: each one's nearest
        possible stored depth `nearest` (t,) int64 (`nearest_depth`) lies behind the farthest stored
        depth of every 8x8 tile its pixel `box` (first and last column and row, `rasterize.pixel_box`)
        touches. Only triangles within 2 x 2 tiles are tested (the others are kept). Exact: a fragment
        behind the stored depth fails GL_LESS whatever the draw order, so skipping it changes no pixel."""
        height, width = self._shape
        tiles = np.full((-(-height // _TILE), -(-width // _TILE)), DEPTH_MAX, dtype=np.int64)
        stored = (self._best >> ORDER_BITS).reshape(height, width)
        rows, cols = height // _TILE * _TILE, width // _TILE * _TILE
        tiles[:rows // _TILE, :cols // _TILE] = stored[:rows, :cols].reshape(
            rows // _TILE, _TILE, cols // _TILE, _TILE).max(axis=(1, 3))  # the edge tiles stay at DEPTH_MAX
        x_lo, x_hi, y_lo, y_hi = (v // _TILE for v in box)
        small = (x_lo <= x_hi) & (y_lo <= y_hi) & (x_hi - x_lo <= 1) & (y_hi - y_lo <= 1)
        ty0, ty1 = np.clip(y_lo, 0, len(tiles) - 1), np.clip(y_hi, 0, len(tiles) - 1)
        tx0, tx1 = np.clip(x_lo, 0, tiles.shape[1] - 1), np.clip(x_hi, 0, tiles.shape[1] - 1)
        farthest = np.maximum(np.maximum(tiles[ty0, tx0], tiles[ty0, tx1]),
                              np.maximum(tiles[ty1, tx0], tiles[ty1, tx1]))
        result: NDArray[np.bool_] = small & (nearest > farthest)
        return result

    def visible(self) -> Visible:
        pixel = np.flatnonzero(self._best != self._cleared)
        best = self._best[pixel]
        if not self.depth_test:
            return Visible(pixel, best, None)
        return Visible(pixel, best & _ORDER_MASK, best >> ORDER_BITS)


@dataclass(frozen=True)
class DepthPlanes:
    """Window z of each triangle as a plane, as llvmpipe sets it up: z at the integer pixel (x, y_down)
    is fma(dzdy, y_down, fma(dzdx, x, z0)). (t,) float32 each."""

    z0: NDArray[np.float32]
    dzdx: NDArray[np.float32]
    dzdy: NDArray[np.float32]


def depth_planes(down: NDArray[np.float32], fixed: NDArray[np.int64]) -> DepthPlanes:
    """lp_state_setup.c's plane of z, in float32 and unfused, from the unsnapped y-down window
    coordinates `down` (t, 3, 3) float32. llvmpipe sets up a triangle of negative (y-up, snapped)
    area with its first two vertices swapped (v1, v0, v2), which changes the plane's rounding, so
    `fixed` (t, 3, 2) int64 decides the order."""
    swap = signed_area(fixed) < 0
    v0 = np.where(swap[:, None], down[:, 1], down[:, 0])
    v1 = np.where(swap[:, None], down[:, 0], down[:, 1])
    v2 = down[:, 2]
    dx01, dy01 = v0[:, 0] - v1[:, 0], v0[:, 1] - v1[:, 1]
    dx20, dy20 = v2[:, 0] - v0[:, 0], v2[:, 1] - v0[:, 1]
    dz01, dz20 = v0[:, 2] - v1[:, 2], v2[:, 2] - v0[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):  # zero area: the triangle covers nothing
        inverse_area = F32(1) / (dx01 * dy20 - dy01 * dx20)
        dzdx = dz01 * (dy20 * inverse_area) - dz20 * (dy01 * inverse_area)
        dzdy = dz20 * (dx01 * inverse_area) - dz01 * (dx20 * inverse_area)
        z0 = v0[:, 2] - (dzdx * (v0[:, 0] - F32(0.5)) + dzdy * (v0[:, 1] - F32(0.5)))
    return DepthPlanes(z0.astype(F32, copy=False), dzdx.astype(F32, copy=False), dzdy.astype(F32, copy=False))


def depth_at(planes: DepthPlanes, triangle: NDArray[np.int64], x: NDArray[np.int64],
             y_down: NDArray[np.int64]) -> NDArray[np.int64]:
    """The stored depth (f,) int64 of fragments at pixels (x, y_down) of `triangle` (f,) int64:
    lp_bld_interp.c's fma(dzdy, y, fma(dzdx, x, z0)) in float32, clamped to [0, 1], then
    lp_bld_depth.c's round(z * (2^24 - 1)) in float32, ties to even."""
    # Each fused multiply-add as `transforms32.fma32` does it (the float64 product of float32 values
    # is exact, one rounding to float32 after the sum), with the planes gathered as float64 at once.
    z = np.take(planes.dzdx.astype(np.float64), triangle)
    z *= x
    z += np.take(planes.z0, triangle)
    z32 = z.astype(F32)
    z = np.take(planes.dzdy.astype(np.float64), triangle)
    z *= y_down
    z += z32
    z32 = z.astype(F32)
    np.clip(z32, F32(0), F32(1), out=z32)
    z32 *= F32(DEPTH_MAX)
    stored: NDArray[np.int64] = np.rint(z32).astype(np.int64)
    return stored


def nearest_depth(planes: DepthPlanes, down: NDArray[np.float32], which: NDArray[np.int64]) -> NDArray[np.int64]:
    """A stored depth no fragment of each triangle `which` (k,) can lie in front of, (k,) int64: its nearest vertex,
    less a pixel's change of the plane twice over (a covered center lies within 1/256 pixel of the
    unsnapped triangle, and the float32 evaluation errs by far less than a pixel's change), less two
    steps of the buffer for the rounding. A triangle whose plane is not finite gets 0 (never hidden)."""
    slope = np.abs(planes.dzdx[which].astype(np.float64)) + np.abs(planes.dzdy[which])
    nearest = down[which, :, 2].min(axis=1) - 2.0 * slope - 1e-6
    with np.errstate(invalid="ignore"):
        stored = np.floor(np.clip(nearest, 0.0, 1.0) * DEPTH_MAX) - 2
    bound: NDArray[np.int64] = np.where(np.isfinite(stored), stored, 0).astype(np.int64)
    return bound

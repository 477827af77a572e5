"""Clip positions to window coordinates and llvmpipe's fixed point, in Mesa's float32 arithmetic.

Where a pixel center lies on a triangle's edge within a float32 rounding, or two depths are one step
of the 24-bit buffer apart, the float32 values of a real implementation decide the pixel, so the
reference computes the vertices' window positions exactly as Mesa 22.3's llvmpipe does (measured bit
for bit against GL_FEEDBACK, see tests/test_exactness.py):

- the vertex program's clip position (`transforms32.transform_points32` with `transforms32.mvp32`);
- the draw module's viewport (draw_llvm.c generate_viewport): 1/w, x * (1/w), then a fused
  multiply-add with the viewport's scale and translate. OSMesa's buffer is a window-system one whose
  row 0 is the top, so gallium's window y points down: y_down = y_ndc * (-h/2) + h/2;
- the snap of lp_setup_tri.c: round((v - 0.5) * 256) of those float32 coordinates, ties to even.

The rest of the reference works in y-up window coordinates (row 0 at the bottom); `snap_down`
returns the snapped vertices in that frame exactly (integers), and `Window` carries both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..transforms32 import fma32
from .rasterize import SUBPIXEL

F32 = np.float32


def viewport_scale(width: int, height: int) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """The gallium viewport of glViewport(0, 0, width, height) on OSMesa (st_atom_viewport.c, y
    inverted): scale (w/2, -h/2, 1/2) and translate (w/2, h - h/2, 1/2), float32 (3,) each."""
    half_w, half_h = F32(width * 0.5), F32(height * 0.5)
    return np.array([half_w, -half_h, 0.5], F32), np.array([half_w, F32(height) - half_h, 0.5], F32)


@dataclass(frozen=True)
class Window:
    """Vertices in window coordinates, as llvmpipe holds them.

    down : (..., 3) float32 x, y (pointing down: gallium's frame), z of each vertex
    w    : (...) float32 clip-space w (for perspective-correct interpolation)
    """

    down: NDArray[np.float32]
    w: NDArray[np.float32]


def to_window32(clip: NDArray[np.float32], width: int, height: int) -> Window:
    """draw_llvm.c generate_viewport() of clip positions (..., 4) float32."""
    w = clip[..., 3]
    with np.errstate(divide="ignore", invalid="ignore"):  # w = 0 only on a vertex the clipper removes
        ndc = clip[..., :3] * (F32(1) / w)[..., None]
    scale, translate = viewport_scale(width, height)
    return Window(fma32(ndc, scale, translate), w)


def to_window32_c(clip: NDArray[np.float32], width: int, height: int) -> Window:
    """The viewport of a vertex made by the clipper (draw_pipe_clip.c interp()): the same transform in
    C float, unfused, (x * (1/w)) * scale + translate."""
    w = clip[..., 3]
    scale, translate = viewport_scale(width, height)
    # A plane cut before the near plane's can make a vertex behind the eye (w <= 0) that a later cut
    # removes; its window position is computed, as Mesa computes it, and never used.
    with np.errstate(divide="ignore", invalid="ignore"):
        down: NDArray[np.float32] = (clip[..., :3] * (F32(1) / w)[..., None]) * scale + translate
    return Window(down, w)


def snap_down(down: NDArray[np.float32], height: int) -> NDArray[np.int64]:
    """llvmpipe's fixed-point vertices (..., 2) int64 from y-down float32 window x, y (..., >= 2):
    round((v - 0.5) * 256), ties to even, moved into the y-up frame of `rasterize.cover` (pixel
    centers at 256 p + 128) exactly: X = sx + 128, Y = 256 h - 128 - sy."""
    s: NDArray[np.int64] = np.rint((down[..., :2] - F32(0.5)) * F32(SUBPIXEL)).astype(np.int64)
    s[..., 0] += SUBPIXEL // 2
    s[..., 1] = SUBPIXEL * height - SUBPIXEL // 2 - s[..., 1]
    return s


def up_xy(down: NDArray[np.float32], height: int) -> NDArray[np.float64]:
    """Window x, y (..., 2) float64 in the y-up frame (y_up = h - y_down, exact in float64), for the
    interpolation planes."""
    xy = down[..., :2].astype(np.float64)
    xy[..., 1] = height - xy[..., 1]
    return xy

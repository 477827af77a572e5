"""Rasterization: coverage and the fill rule, snapping, clipping, interpolation, depth, culling, ids.

Coordinates in the `cover` tests are window coordinates, y up, pixel (x, y) has its center at
(x + 0.5, y + 0.5). Rendered images have row 0 at the top: image row = height - 1 - y.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from lightlab.raster.clipping import ClippedTriangles, clip_triangles
from lightlab.raster.depth import DEPTH_MAX
from lightlab.raster.rasterize import SUBPIXEL, barycentric_planes, cover, perspective_weights, signed_area
from lightlab.raster.viewport import snap_down, to_window32
from lightlab.renderers.reference import render
from lightlab.renderers.result import RenderResult
from lightlab.scene import Scene, parse_scene

Tri = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
RED = [1.0, 0.0, 0.0, 1.0]
GREEN = [0.0, 1.0, 0.0, 1.0]
BLUE = [0.0, 0.0, 1.0, 1.0]


# ---------------------------------------------------------------- helpers


def snap(xy: NDArray[np.float64]) -> NDArray[np.int64]:
    """Y-up window x, y to llvmpipe's fixed point (1/256 pixel, ties to even), the frame of `cover`."""
    return np.rint(np.asarray(xy) * SUBPIXEL).astype(np.int64)


def coverage(tris: list[Tri], width: int, height: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """(count, owner): how many triangles cover each pixel and the last one that does, (height, width)
    indexed [y, x] with y up; owner -1 where none."""
    fixed = snap(np.asarray(tris, dtype=np.float64).reshape(-1, 3, 2))
    frags = cover(fixed, width, height)
    count = np.zeros((height, width), dtype=np.int64)
    np.add.at(count, (frags.y, frags.x), 1)
    owner = np.full((height, width), -1, dtype=np.int64)
    owner[frags.y, frags.x] = frags.triangle
    return count, owner


def pixels(tris: list[Tri], width: int, height: int) -> set[tuple[int, int]]:
    count, _ = coverage(tris, width, height)
    ys, xs = np.nonzero(count)
    return {(int(x), int(y)) for x, y in zip(xs, ys, strict=True)}


def reversed_tri(t: Tri) -> Tri:
    return (t[0], t[2], t[1])


def ortho_scene(objects: list[dict[str, Any]], width: int = 8, height: int = 8, **fields: Any) -> Scene:
    """An ortho camera on [-1, 1]^2 from (0, 0, 5), lighting off (vertex colors show)."""
    doc: dict[str, Any] = {
        "format": "lightlab-scene/1",
        "viewport": {"width": width, "height": height},
        "camera": {"projection": "ortho", "left": -1, "right": 1, "bottom": -1, "top": 1},
        "lighting": False,
        "objects": objects,
    }
    doc.update(fields)
    return parse_scene(doc)


def rect(x0: float, y0: float, x1: float, y1: float, z: float = 0.0, ccw: bool = True,
         colors: list[list[float]] | None = None) -> dict[str, Any]:
    """An inline rectangle in the plane z (world), counter-clockwise seen from +z unless ccw=False."""
    mesh: dict[str, Any] = {
        "positions": [[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]],
        "normals": [[0, 0, 1]] * 4,
        "indices": [[0, 1, 2], [0, 2, 3]] if ccw else [[0, 2, 1], [0, 3, 2]],
    }
    if colors is not None:
        mesh["colors"] = colors
    return mesh


def obj(mesh: dict[str, Any], color: list[float] | None = None, **fields: Any) -> dict[str, Any]:
    out: dict[str, Any] = {"mesh": mesh, **fields}
    if color is not None:
        out["color"] = color
    return out


def covered(result: RenderResult) -> NDArray[np.bool_]:
    return result.object_id >= 0


# ---------------------------------------------------------------- shared edges: covered exactly once


@pytest.mark.parametrize("winding", ["ccw", "cw"])
@pytest.mark.parametrize("order", ["ab", "ba"])
def test_horizontal_shared_edge_through_centers(winding: str, order: str) -> None:
    # the edge y = 4.5 passes through the centers of row 4
    above: Tri = ((0, 4.5), (8, 4.5), (4, 8))
    below: Tri = ((0, 4.5), (4, 0), (8, 4.5))
    if winding == "cw":
        above, below = reversed_tri(above), reversed_tri(below)
    tris = [above, below] if order == "ab" else [below, above]
    count, owner = coverage(tris, 8, 8)
    assert count.max() == 1
    np.testing.assert_array_equal(count[4], 1)  # every center of row 4 is on the open edge
    # the edge is the *bottom* edge of the triangle above (interior above it, y up): it owns it
    assert set(owner[4].tolist()) == {tris.index(above)}


@pytest.mark.parametrize("winding", ["ccw", "cw"])
def test_vertical_shared_edge_through_centers(winding: str) -> None:
    # the edge x = 3.5 passes through the centers of column 3
    left: Tri = ((3.5, 0), (3.5, 8), (0, 4))
    right: Tri = ((3.5, 0), (8, 4), (3.5, 8))
    if winding == "cw":
        left, right = reversed_tri(left), reversed_tri(right)
    count, owner = coverage([left, right], 8, 8)
    assert count.max() == 1
    np.testing.assert_array_equal(count[:, 3], 1)
    # it is the *left* edge of the right triangle: the right one owns column 3
    np.testing.assert_array_equal(owner[:, 3], 1)


def test_diagonal_shared_edge_through_centers() -> None:
    # the square [0,8]^2 split along y = x: the centers (k+0.5, k+0.5) lie on the diagonal
    lower_right: Tri = ((0, 0), (8, 0), (8, 8))
    upper_left: Tri = ((0, 0), (8, 8), (0, 8))
    count, owner = coverage([lower_right, upper_left], 8, 8)
    np.testing.assert_array_equal(count, 1)  # the whole viewport, each pixel once
    # the diagonal is a left edge of the lower-right triangle (interior on its +x side)
    np.testing.assert_array_equal(np.diag(owner), 0)


def test_anti_diagonal_shared_edge_through_centers() -> None:
    # split along x + y = 8: the centers (k+0.5, 7.5-k) lie on it
    lower_left: Tri = ((0, 0), (8, 0), (0, 8))
    upper_right: Tri = ((8, 0), (8, 8), (0, 8))
    count, owner = coverage([lower_left, upper_right], 8, 8)
    np.testing.assert_array_equal(count, 1)
    # x + y = 8 going down-right is the left/bottom side of the upper-right triangle
    np.testing.assert_array_equal(np.fliplr(owner).diagonal(), 1)


def test_fan_around_a_vertex_on_a_pixel_center() -> None:
    # 8 triangles around (4.5, 4.5) (the center of pixel (4, 4)), their outer vertices on the
    # square [0.5, 8.5]^2 whose sides run through pixel centers.
    c = (4.5, 4.5)
    ring = [(0.5, 0.5), (4.5, 0.5), (8.5, 0.5), (8.5, 4.5), (8.5, 8.5), (4.5, 8.5), (0.5, 8.5), (0.5, 4.5)]
    fan: list[Tri] = [(c, ring[k], ring[(k + 1) % 8]) for k in range(8)]
    count, _ = coverage(fan, 10, 10)
    assert count.max() == 1
    assert count[4, 4] == 1  # the shared vertex's own pixel: exactly one triangle
    # the union is the square: its left (x = 0.5) and bottom (y = 0.5) sides are in, its right
    # (x = 8.5) and top (y = 8.5) sides are out -> exactly pixels x, y in 0..7
    expected = np.zeros((10, 10), dtype=np.int64)
    expected[0:8, 0:8] = 1
    np.testing.assert_array_equal(count, expected)


def test_fan_with_irregular_angles_around_a_pixel_center() -> None:
    c = (8.5, 8.5)
    angles = [0, 37, 90, 135, 180, 200, 270, 300]
    ring = [(8.5 + 6 * math.cos(math.radians(a)), 8.5 + 6 * math.sin(math.radians(a))) for a in angles]
    fan: list[Tri] = [(c, ring[k], ring[(k + 1) % len(ring)]) for k in range(len(ring))]
    count, _ = coverage(fan, 17, 17)
    assert count.max() == 1
    assert count[8, 8] == 1
    # the pixels next to the vertex, all deep inside the fan, are covered once
    np.testing.assert_array_equal(count[6:11, 6:11], 1)


def test_jittered_mesh_covers_every_pixel_exactly_once() -> None:
    # a 4x4-cell grid over [0, 16]^2 whose inner vertices move to pixel centers and pixel
    # corners, so many edges and vertices lie exactly on pixel centers
    rng = np.random.default_rng(7)
    n = 4
    pts = np.zeros((n + 1, n + 1, 2))
    for i in range(n + 1):
        for j in range(n + 1):
            x, y = 4.0 * i, 4.0 * j
            if 0 < i < n:
                x += float(rng.choice([-1.5, -1.0, -0.5, 0.5, 1.0, 1.5]))
            if 0 < j < n:
                y += float(rng.choice([-1.5, -1.0, -0.5, 0.5, 1.0, 1.5]))
            pts[i, j] = (x + 0.5 if 0 < i < n else x, y + 0.5 if 0 < j < n else y)
    tris: list[Tri] = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = (tuple(pts[i, j]), tuple(pts[i + 1, j]), tuple(pts[i + 1, j + 1]), tuple(pts[i, j + 1]))
            if (i + j) % 2:
                tris += [(a, b, c), (a, c, d)]
            else:
                tris += [(a, b, d), (b, c, d)]
    count, _ = coverage(tris, 16, 16)
    np.testing.assert_array_equal(count, 1)


# ---------------------------------------------------------------- the fill rule


def test_fill_rule_left_and_bottom_edges_in_right_and_top_out() -> None:
    # a rectangle with its sides on pixel centers: x = 2.5 (left), 5.5 (right), y = 1.5 (bottom),
    # 4.5 (top). Centers on the left and bottom sides are in, on the right and top sides out.
    rect_tris: list[Tri] = [((2.5, 1.5), (5.5, 1.5), (5.5, 4.5)), ((2.5, 1.5), (5.5, 4.5), (2.5, 4.5))]
    assert pixels(rect_tris, 8, 8) == {(x, y) for x in (2, 3, 4) for y in (1, 2, 3)}


def test_fill_rule_on_a_right_triangle_and_its_mirror() -> None:
    # (1.5,1.5) (5.5,1.5) (1.5,5.5): left side x = 1.5 and bottom y = 1.5 are in; the hypotenuse
    # x + y = 7 (center sum x + y + 1) runs up-left: a right/top edge, out.
    lower: Tri = ((1.5, 1.5), (5.5, 1.5), (1.5, 5.5))
    expected_lower = {(x, y) for x in range(8) for y in range(8) if x >= 1 and y >= 1 and x + y < 6}
    assert pixels([lower], 8, 8) == expected_lower
    assert (1, 1) in expected_lower and (1, 4) in expected_lower and (1, 5) not in expected_lower
    # the mirror (5.5,1.5) (5.5,5.5) (1.5,5.5) owns the hypotenuse (its left/bottom side) but not
    # its right side x = 5.5 nor its top y = 5.5
    upper: Tri = ((5.5, 1.5), (5.5, 5.5), (1.5, 5.5))
    expected_upper = {(x, y) for x in range(8) for y in range(8) if x <= 4 and y <= 4 and x + y >= 6}
    assert pixels([upper], 8, 8) == expected_upper
    # together: the square [1.5, 5.5)^2, each pixel once
    count, _ = coverage([lower, upper], 8, 8)
    expected = np.zeros((8, 8), dtype=np.int64)
    expected[1:5, 1:5] = 1
    np.testing.assert_array_equal(count, expected)


def test_fill_rule_does_not_depend_on_vertex_order() -> None:
    t: Tri = ((1.5, 1.5), (5.5, 1.5), (1.5, 5.5))
    rotations: list[Tri] = [t, (t[1], t[2], t[0]), (t[2], t[0], t[1]), reversed_tri(t), (t[1], t[0], t[2])]
    first = pixels([t], 8, 8)
    for r in rotations:
        assert pixels([r], 8, 8) == first


def test_degenerate_triangles_cover_nothing() -> None:
    assert pixels([((0.5, 0.5), (4.5, 4.5), (7.5, 7.5))], 8, 8) == set()
    assert pixels([((3.5, 3.5), (3.5, 3.5), (3.5, 3.5))], 8, 8) == set()


def test_pixels_outside_the_viewport_are_not_produced() -> None:
    frags = cover(snap(np.array([[[-10.0, -10.0], [30.0, -10.0], [-10.0, 30.0]]])), 4, 3)
    assert len(frags.x) == 12  # every pixel of the 4x3 viewport once
    assert frags.x.min() == 0 and frags.x.max() == 3 and frags.y.min() == 0 and frags.y.max() == 2


# ---------------------------------------------------------------- snapping


def test_snap_to_1_256_ties_to_even() -> None:
    assert SUBPIXEL == 256
    xy = np.array([0.5, 1.5, 2.5, 3.5, -0.5, -1.5, -2.5, 0.4, 0.6, 256.0]) / 256.0
    np.testing.assert_array_equal(snap(xy), [0, 2, 2, 4, 0, -2, -2, 0, 1, 256])
    assert snap(np.array([2.5])).dtype == np.int64
    np.testing.assert_array_equal(snap(np.array([[2.5, 1.25]])), [[640, 320]])


@pytest.mark.parametrize(
    ("left", "column2_covered"),
    [
        (2.5, True),  # exactly on the center: a left edge owns it
        (2.5 + 0.5 / 256, True),  # 640.5 -> 640 (even): snapped onto the center
        (2.5 + 1.5 / 256, False),  # 641.5 -> 642 (even): right of the center
        (2.5 + 0.4 / 256, True),  # 640.4 -> 640
        (2.5 + 0.6 / 256, False),  # 640.6 -> 641
        (2.5 - 0.5 / 256, True),  # 639.5 -> 640
    ],
)
def test_snapping_decides_coverage_on_a_left_edge(left: float, column2_covered: bool) -> None:
    tris: list[Tri] = [((left, 0.0), (7.0, 0.0), (7.0, 8.0)), ((left, 0.0), (7.0, 8.0), (left, 8.0))]
    count, _ = coverage(tris, 8, 8)
    assert bool(count[:, 2].all()) is column2_covered
    assert bool(count[:, 2].any()) is column2_covered


@pytest.mark.parametrize(
    ("right", "column5_covered"),
    [
        (5.5, False),  # on the center: a right edge does not own it
        (5.5 + 0.5 / 256, False),  # 1408.5 -> 1408 (even): snapped back onto the center
        (5.5 + 1.5 / 256, True),  # 1409.5 -> 1410: the center is inside
        (5.5 - 0.5 / 256, False),  # 1407.5 -> 1408
    ],
)
def test_snapping_decides_coverage_on_a_right_edge(right: float, column5_covered: bool) -> None:
    tris: list[Tri] = [((1.0, 0.0), (right, 0.0), (right, 8.0)), ((1.0, 0.0), (right, 8.0), (1.0, 8.0))]
    count, _ = coverage(tris, 8, 8)
    assert bool(count[:, 5].all()) is column5_covered
    assert bool(count[:, 5].any()) is column5_covered


def test_signed_area_is_positive_counter_clockwise() -> None:
    fixed = snap(np.array([[[0, 0], [1, 0], [0, 1]], [[0, 0], [0, 1], [1, 0]]], dtype=np.float64))
    np.testing.assert_array_equal(signed_area(fixed), [256 * 256, -256 * 256])


def test_window_coordinates_point_down_and_snap_into_the_y_up_frame() -> None:
    # clip (x, y, z, w) = (0.5, -0.5, 0, 2) -> ndc (0.25, -0.25, 0) -> window x = 1.25 * 8 / 2 = 5,
    # y down = (1 + 0.25) * 4 / 2 = 2.5 (y up 1.5), z = 0.5
    clip = np.array([[0.5, -0.5, 0.0, 2.0], [-1, -1, -1, 1], [1, 1, 1, 1]], dtype=np.float32)
    win = to_window32(clip, 8, 4)
    np.testing.assert_array_equal(win.down, np.array([[5, 2.5, 0.5], [0, 4, 0], [8, 0, 1]], dtype=np.float32))
    np.testing.assert_array_equal(win.w, [2, 1, 1])
    # snapped in the y-up frame: the same as rint(y_up * 256), here exactly
    np.testing.assert_array_equal(snap_down(win.down, 4), [[1280, 384], [0, 0], [2048, 1024]])


def test_perspective_weights_at_pixel_centers() -> None:
    xy = np.array([[[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]])
    frags = cover(snap(xy), 4, 4)
    planes = barycentric_planes(xy)
    bary = perspective_weights(planes, np.ones((1, 3)), frags.triangle, frags.x, frags.y)
    np.testing.assert_allclose(bary.sum(axis=0), 1.0)
    k = int(np.nonzero((frags.x == 0) & (frags.y == 0))[0][0])
    # center (0.5, 0.5): weights (1 - 0.125 - 0.125, 0.125, 0.125)
    np.testing.assert_allclose(bary[:, k], [0.75, 0.125, 0.125])
    # perspective: q_i = b_i / w_i normalized: w = (1, 2, 2) -> (0.75, 0.0625, 0.0625) / 0.875
    mu = perspective_weights(planes, np.array([[1.0, 2.0, 2.0]]), frags.triangle, frags.x, frags.y)
    np.testing.assert_allclose(mu[:, k], np.array([0.75, 0.0625, 0.0625]) / 0.875)


# ---------------------------------------------------------------- clipping


def clip(tris: NDArray[np.float64], width: int = 8, height: int = 8) -> ClippedTriangles:
    """Clip triangles given by their corners' clip positions (t, 3, 4), as the renderer does."""
    clip32 = tris.astype(np.float32)
    return clip_triangles(clip32, to_window32(clip32, width, height).down, width, height)


def check_clipped(original: NDArray[np.float64], out: ClippedTriangles) -> None:
    """Clipped vertices are their weights over the source triangle's vertices (to float32's
    precision), weights sum to 1, and every vertex is inside the view volume."""
    np.testing.assert_allclose(np.einsum("tik,tkc->tic", out.weights, original[out.source]), out.clip, atol=1e-6)
    np.testing.assert_allclose(out.weights.sum(axis=2), 1.0, atol=1e-6)
    x, y, z, w = (out.clip[..., k] for k in range(4))
    for distance in (w - x, w + x, w - y, w + y, w + z, w - z):
        assert np.all(distance >= -1e-6)


def vertex_set(clip: NDArray[np.floating]) -> set[tuple[float, ...]]:
    return {tuple(np.round(v.astype(np.float64), 6).tolist()) for v in clip.reshape(-1, 4)}


def test_clip_near_one_vertex_outside_gives_two_triangles() -> None:
    # v0 = (0,0,-2,1) has z + w = -1 < 0; v1, v2 have z + w = 1. The cuts are halfway:
    # v0 -> v1: t = -1 / (-1 - 1) = 0.5 -> (0.5, 0, -1, 1); v0 -> v2: (0, 0.5, -1, 1)
    tri = np.array([[[0, 0, -2, 1], [1, 0, 0, 1], [0, 1, 0, 1]]], dtype=np.float64)
    out = clip(tri)
    assert len(out.clip) == 2
    np.testing.assert_array_equal(out.source, [0, 0])
    check_clipped(tri, out)
    assert vertex_set(out.clip) == {(0.5, 0, -1, 1), (1, 0, 0, 1), (0, 1, 0, 1), (0, 0.5, -1, 1)}
    # the pieces keep the triangle's winding (same sign of area in x, y after the divide)
    xy = out.clip[..., :2] / out.clip[..., 3:]
    area = (xy[:, 1, 0] - xy[:, 0, 0]) * (xy[:, 2, 1] - xy[:, 0, 1]) - (xy[:, 2, 0] - xy[:, 0, 0]) * (
        xy[:, 1, 1] - xy[:, 0, 1])
    assert np.all(area > 0)


def test_clip_near_two_vertices_outside_gives_one_triangle() -> None:
    # v1, v2 have z + w = -2: cut at t = 1/3 from v0: (1/3, 0, -1, 1) and (0, 1/3, -1, 1)
    tri = np.array([[[0, 0, 0, 1], [1, 0, -3, 1], [0, 1, -3, 1]]], dtype=np.float64)
    out = clip(tri)
    assert len(out.clip) == 1
    check_clipped(tri, out)
    assert vertex_set(out.clip) == vertex_set(np.array([[0, 0, 0, 1], [1 / 3, 0, -1, 1], [0, 1 / 3, -1, 1]]))


def test_clip_far_plane() -> None:
    # v0 = (0,0,3,1): w - z = -2, v1 and v2: w - z = 1. From v1 toward v0 the cut is at
    # t = 1 / (1 + 2) = 1/3: v1 + (v0 - v1)/3 = (2/3, 0, 1, 1); from v2: (0, 2/3, 1, 1)
    tri = np.array([[[0, 0, 3, 1], [1, 0, 0, 1], [0, 1, 0, 1]]], dtype=np.float64)
    out = clip(tri)
    assert len(out.clip) == 2
    check_clipped(tri, out)
    expected = np.array([(2 / 3, 0, 1, 1), (1, 0, 0, 1), (0, 1, 0, 1), (0, 2 / 3, 1, 1)])
    assert vertex_set(out.clip) == vertex_set(expected)


def test_clip_against_the_viewport_sides_as_mesa_does() -> None:
    # Mesa's draw module cuts x and y too: a triangle reaching x = 3w is cut at x = w, and the
    # pixels it covers are those of the part inside
    tri = np.array([[[0, 0, 0, 1], [3, 0, 0, 1], [0, 0.5, 0, 1]]], dtype=np.float64)
    out = clip(tri)
    check_clipped(tri, out)
    assert np.all(out.clip[..., 0] <= 1.0)
    assert vertex_set(out.clip) == vertex_set(np.array([(0, 0, 0, 1), (1, 0, 0, 1), (1, 1 / 3, 0, 1),
                                                        (0, 0.5, 0, 1)]))


def test_clip_both_planes_and_draw_order() -> None:
    tris = np.array([
        [[0, 0, 0, 1], [1, 0, 0, 1], [0, 1, 0, 1]],  # inside: kept as is
        [[-1, 0, -3, 1], [1, 0, 3, 1], [0, 1, 0, 1]],  # crosses near and far
        [[0, 0, -5, 1], [1, 0, -5, 1], [0, 1, -5, 1]],  # entirely before near: dropped
        [[0, 0, 5, 1], [1, 0, 5, 1], [0, 1, 5, 1]],  # entirely beyond far: dropped
        [[0, 0, -2, 1], [1, 0, 0, 1], [0, 1, 0, 1]],  # crosses near
    ], dtype=np.float64)
    out = clip(tris)
    check_clipped(tris, out)
    assert out.source.tolist() == sorted(out.source.tolist())  # still in draw order
    assert set(out.source.tolist()) == {0, 1, 4}
    k = out.source.tolist().index(0)
    np.testing.assert_array_equal(out.clip[k], tris[0])
    np.testing.assert_array_equal(out.weights[k], np.eye(3))
    # the near+far triangle is a 4- or 5-gon: 2 or 3 pieces, all inside
    assert out.source.tolist().count(1) in (2, 3)


def test_clip_nothing_to_clip_is_identity() -> None:
    tris = np.array([[[0, 0, 0, 1], [1, 0, 0.5, 1], [0, 1, -0.5, 1]]], dtype=np.float64)
    out = clip(tris)
    np.testing.assert_array_equal(out.clip, tris)
    np.testing.assert_array_equal(out.weights, [np.eye(3)])


def floor_scene(height: int, far: float = 100.0, z_far_edge: float = -40.0, **fields: Any) -> Scene:
    # eye at the origin looking down -z (view = identity), fovy 90 (f = 1); a floor at y = -1
    # from z = -1 to z = z_far_edge, drawn in plain white.
    return parse_scene({
        "format": "lightlab-scene/1",
        "viewport": {"width": 4, "height": height},
        "camera": {"eye": [0, 0, 0], "center": [0, 0, -1], "fovy": 90, "near": 0.5, "far": far},
        "lighting": False,
        "objects": [{"mesh": {
            "positions": [[-1, -1, -1], [1, -1, -1], [-z_far_edge, -1, z_far_edge], [z_far_edge, -1, z_far_edge]],
            "normals": [[0, 1, 0]] * 4, "indices": [[0, 1, 2], [0, 2, 3]]}}],
        **fields,
    })


def test_big_plane_through_the_near_plane_is_clipped_not_dropped() -> None:
    # a 200 x 200 floor at y = -1 under the default camera (eye (0,0,5), near 0.1): its corners
    # at z = +100 lie behind the eye, so both triangles cross the near plane.
    scene = parse_scene({
        "format": "lightlab-scene/1",
        "viewport": {"width": 16, "height": 16},
        "lighting": False,
        "objects": [{"mesh": {"primitive": "plane", "width": 200, "depth": 200},
                     "transform": [{"translate": [0, -1, 0]}]}],
    })
    result = render(scene)
    # the floor is below the horizon: the bottom half is covered (even the row just below the
    # horizon: center y_ndc = -1/16, point at -z = 2.414 * 16 = 38.6 < far), the top half is not
    assert np.all(result.object_id[8:] == 0)
    assert np.all(result.object_id[:8] == -1)
    assert np.all(result.image[8:] == 255) and np.all(result.image[:8] == 0)


def test_clipped_triangle_interpolates_from_the_original_vertices() -> None:
    # eye at the origin looking down -z, fovy 90; a floor at y = -1 from z = +10 (behind the eye)
    # to z = -10, colored c(z) = (z + 10) / 20 (gray): 1 at z = +10, 0 at z = -10.
    # Row y (from the bottom, height 8) has y_ndc = (y + 0.5) / 4 - 1 and shows the floor at
    # -z = 1 / |y_ndc|: row 0: z = -1/0.875 = -1.142857, c = 0.442857 -> 112.93 -> 113
    #                   row 1: z = -1/0.625 = -1.6, c = 0.42 -> 107.1 -> 107
    scene = parse_scene({
        "format": "lightlab-scene/1",
        "viewport": {"width": 4, "height": 8},
        "camera": {"eye": [0, 0, 0], "center": [0, 0, -1], "fovy": 90, "near": 0.5, "far": 100},
        "lighting": False,
        "objects": [{"mesh": {
            "positions": [[-10, -1, 10], [10, -1, 10], [10, -1, -10], [-10, -1, -10]],
            "normals": [[0, 1, 0]] * 4,
            "colors": [[1, 1, 1, 1], [1, 1, 1, 1], [0, 0, 0, 1], [0, 0, 0, 1]],
            "indices": [[0, 2, 1], [0, 3, 2]]}}],
    })
    image = render(scene).image
    for y, expected in ((0, 113), (1, 107)):
        row = image[7 - y]
        assert np.all(np.abs(row.astype(int) - expected) <= 1), (y, row[:, 0])


def test_far_plane_clips_the_floor() -> None:
    # height 32: row y has y_ndc = (y + 0.5)/16 - 1 and shows the floor at -z = 1/|y_ndc|:
    # y = 13: y_ndc = -0.15625, -z = 6.4 (inside far 10); y = 14: -0.09375, -z = 10.67 (beyond 10)
    # y = 15: -0.03125, -z = 32 (inside far 100, inside the floor that ends at -z = 40)
    near_far = render(floor_scene(32, far=10.0)).object_id
    rows_covered = [bool(np.all(near_far[31 - y] == 0)) for y in range(16)]
    assert rows_covered == [True] * 14 + [False, False]
    assert np.all(near_far[31 - 14] == -1) and np.all(near_far[:16] == -1)
    deep = render(floor_scene(32, far=100.0)).object_id
    assert all(bool(np.all(deep[31 - y] == 0)) for y in range(16))
    assert np.all(deep[:16] == -1)


def test_objects_entirely_beyond_far_or_before_near_are_not_drawn() -> None:
    base = {"format": "lightlab-scene/1", "viewport": {"width": 4, "height": 4}, "lighting": False,
            "camera": {"eye": [0, 0, 0], "center": [0, 0, -1], "fovy": 90, "near": 1, "far": 10}}
    for z, visible in ((-20.0, False), (-5.0, True), (-0.5, False), (3.0, False)):
        scene = parse_scene({**base, "objects": [{"mesh": rect(-10, -10, 10, 10, z=z)}]})
        assert bool(covered(render(scene)).any()) is visible, z


# ---------------------------------------------------------------- shading and interpolation


def triangle_mesh(colors: list[list[float]], normals: Sequence[Sequence[float]] | None = None) -> dict[str, Any]:
    # one big counter-clockwise triangle over the view
    return {"positions": [[-1, -1, 0], [3, -1, 0], [-1, 3, 0]],
            "normals": normals if normals is not None else [[0, 0, 1]] * 3,
            "colors": colors, "indices": [[0, 1, 2]]}


def test_flat_shading_uses_the_last_vertex_color() -> None:
    scene = ortho_scene([obj(triangle_mesh([RED, GREEN, BLUE]))], shade_model="flat")
    image = render(scene).image
    assert np.all(image == [0, 0, 255])
    # the same triangle listed from another vertex: its (new) last vertex gives the color
    mesh = triangle_mesh([RED, GREEN, BLUE])
    mesh["indices"] = [[1, 2, 0]]
    assert np.all(render(ortho_scene([obj(mesh)], shade_model="flat")).image == [255, 0, 0])


def test_flat_shading_per_triangle() -> None:
    # two triangles of one mesh with different last vertices
    mesh = rect(-1, -1, 1, 1, colors=[RED, GREEN, BLUE, [1, 1, 0, 1]])  # (0,1,2) ends in blue, (0,2,3) in yellow
    result = render(ortho_scene([obj(mesh)], shade_model="flat"))
    image, tri = result.image, result.triangle_id
    assert np.all(image[tri == 0] == [0, 0, 255])
    assert np.all(image[tri == 1] == [255, 255, 0])
    assert (tri == 0).any() and (tri == 1).any()


def test_flat_shading_with_lighting_uses_the_last_vertex_lit_color() -> None:
    # normals: the last vertex faces the light (0.04 + 0.8 = 0.84 -> 214), the others away (0.04 -> 10)
    normals = [[0, 0, -1], [0, 0, -1], [0, 0, 1]]
    scene = ortho_scene([obj(triangle_mesh([RED, GREEN, BLUE], normals))], shade_model="flat", lighting=True,
                        lights=[{}])
    assert np.all(render(scene).image == 214)
    normals = [[0, 0, 1], [0, 0, 1], [0, 0, -1]]
    scene = ortho_scene([obj(triangle_mesh([RED, GREEN, BLUE], normals))], shade_model="flat", lighting=True,
                        lights=[{}])
    assert np.all(render(scene).image == 10)


def test_smooth_shading_interpolates() -> None:
    image = render(ortho_scene([obj(triangle_mesh([RED, GREEN, BLUE]))])).image
    assert len({tuple(p) for p in image.reshape(-1, 3).tolist()}) > 10
    # at the pixel center (0.5, 0.5) in window coordinates (ortho: world x = -0.875, y = -0.875):
    # barycentric weights (1 - 0.03125 - 0.03125, 0.03125, 0.03125) over the 4x4-unit triangle
    np.testing.assert_array_equal(image[7, 0], [px(0.9375), px(0.03125), px(0.03125)])


def px(c: float) -> int:
    return int(np.rint(min(max(c, 0.0), 1.0) * 255.0))


def test_perspective_correct_interpolation() -> None:
    # eye at the origin looking down -z, fovy 90 (f = 1), viewport 4 x 8. A floor at y = -1 from
    # z = -1 (black) to z = -4 (white): color c = (-z - 1) / 3, exact in both triangles.
    # Row y (from the bottom) has y_ndc = (y + 0.5)/4 - 1 and shows the floor at -z = 1/|y_ndc|:
    #   y = 0: -z = 1/0.875 = 1.142857 -> c = 0.047619 -> 12   (screen-linear would be 0.1667 -> 42)
    #   y = 1: -z = 1/0.625 = 1.6      -> c = 0.2      -> 51   (screen-linear 0.5 -> 128)
    #   y = 2: -z = 1/0.375 = 2.6667   -> c = 0.5556   -> 142  (screen-linear 0.8333 -> 212)
    #   y = 3: y_ndc = -0.125, above the floor's far edge (y_ndc = -1/4): background
    scene = parse_scene({
        "format": "lightlab-scene/1",
        "viewport": {"width": 4, "height": 8},
        "camera": {"eye": [0, 0, 0], "center": [0, 0, -1], "fovy": 90, "near": 0.5, "far": 10},
        "lighting": False,
        "clear_color": [0, 0, 1, 1],
        "objects": [{"mesh": {
            "positions": [[-1, -1, -1], [1, -1, -1], [4, -1, -4], [-4, -1, -4]],
            "normals": [[0, 1, 0]] * 4,
            "colors": [[0, 0, 0, 1], [0, 0, 0, 1], [1, 1, 1, 1], [1, 1, 1, 1]],
            "indices": [[0, 1, 2], [0, 2, 3]]}}],
    })
    image = render(scene).image
    for y, expected in ((0, 12), (1, 51), (2, 142)):
        assert np.all(image[7 - y] == expected), (y, image[7 - y, :, 0])
    assert np.all(image[7 - 3] == [0, 0, 255])
    assert np.all(image[:4] == [0, 0, 255])


def test_depth_is_interpolated_linearly_in_window_space() -> None:
    # same floor: window z at row 1 from the projection of z = -1.6 (near 0.5, far 10):
    # z_ndc = (f + n)/(f - n) + 2fn/((f - n) z) = 10.5/9.5 + 10/(9.5 * -1.6) -> z_w = (z_ndc + 1)/2
    # The buffer holds 24 bits of what float32 arithmetic computes (a float32 ulp here is 6e-8, a step
    # of the buffer 6e-8 too): within a few steps of the exact value, and all four pixels alike.
    result = render(floor_scene(8, far=10.0, z_far_edge=-4.0))
    z_ndc = 10.5 / 9.5 + 10.0 / (9.5 * -1.6)
    np.testing.assert_allclose(result.depth[6], (z_ndc + 1) / 2, atol=4 / DEPTH_MAX)
    stored = result.depth * DEPTH_MAX
    assert np.all(np.abs(stored - np.rint(stored)) < 1e-6)  # stored values, 0 .. 2^24 - 1


# ---------------------------------------------------------------- depth test


@pytest.mark.parametrize("near_first", [True, False])
def test_depth_test_nearer_wins_regardless_of_order(near_first: bool) -> None:
    near = obj(rect(-1, -1, 1, 1, z=1.0), color=GREEN)  # eye z = -4
    far = obj(rect(-1, -1, 1, 1, z=0.0), color=RED)  # eye z = -5
    objects = [near, far] if near_first else [far, near]
    result = render(ortho_scene(objects))
    assert np.all(result.image == [0, 255, 0])
    assert np.all(result.object_id == (0 if near_first else 1))
    # ortho near -10, far 10: z_ndc = -2/20 * z_eye = 0.4 -> z_w = 0.7
    np.testing.assert_allclose(result.depth, 0.7)


def test_depth_test_partial_overlap() -> None:
    near = obj(rect(0, 0, 1, 1, z=1.0), color=GREEN)  # the top-right quarter
    far = obj(rect(-1, -1, 1, 1, z=0.0), color=RED)
    result = render(ortho_scene([near, far]))
    assert np.all(result.image[:4, 4:] == [0, 255, 0])  # top right
    assert np.all(result.image[4:, :] == [255, 0, 0]) and np.all(result.image[:, :4] == [255, 0, 0])


@pytest.mark.parametrize("depth_test", [True, False])
def test_equal_depth_first_drawn_wins_with_depth_test(depth_test: bool) -> None:
    first = obj(rect(-1, -1, 1, 1, z=0.5), color=RED)
    second = obj(rect(-1, -1, 1, 1, z=0.5), color=GREEN)
    result = render(ortho_scene([first, second], depth_test=depth_test))
    # GL_LESS: the second fragment's equal depth does not pass; painter's order: the last wins
    assert np.all(result.image == ([255, 0, 0] if depth_test else [0, 255, 0]))


def test_depth_test_off_is_painters_order() -> None:
    near = obj(rect(-1, -1, 1, 1, z=1.0), color=GREEN)
    far = obj(rect(-1, -1, 1, 1, z=0.0), color=RED)
    assert np.all(render(ortho_scene([near, far], depth_test=False)).image == [255, 0, 0])
    assert np.all(render(ortho_scene([far, near], depth_test=False)).image == [0, 255, 0])


def test_depth_test_within_one_mesh() -> None:
    # one mesh, the far quad listed after the near one: the near one still shows
    mesh = {
        "positions": [[-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1], [-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]],
        "normals": [[0, 0, 1]] * 8,
        "colors": [GREEN] * 4 + [RED] * 4,
        "indices": [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]],
    }
    result = render(ortho_scene([obj(mesh)]))
    assert np.all(result.image == [0, 255, 0])
    assert set(np.unique(result.triangle_id).tolist()) <= {0, 1}
    result = render(ortho_scene([obj(mesh)], depth_test=False))
    assert np.all(result.image == [255, 0, 0])


def test_depth_exactly_one_fails_gl_less() -> None:
    # world z = -5 is eye z = -10 = the ortho far plane: z_w = 1, which is not less than the
    # cleared depth 1. Without the depth test it is drawn.
    quad = obj(rect(-1, -1, 1, 1, z=-5.0), color=GREEN)
    assert not covered(render(ortho_scene([quad]))).any()
    assert np.all(render(ortho_scene([quad], depth_test=False)).image == [0, 255, 0])


def test_background_and_cleared_buffers() -> None:
    result = render(ortho_scene([], clear_color=[0.2, 0.4, 0.6, 0.0]))
    assert np.all(result.image == [51, 102, 153])
    assert np.all(result.depth == 1.0)
    assert np.all(result.object_id == -1) and np.all(result.triangle_id == -1)


# ---------------------------------------------------------------- face culling


@pytest.mark.parametrize(
    ("cull_face", "front_face", "ccw_visible", "cw_visible"),
    [
        ("none", "ccw", True, True),
        ("back", "ccw", True, False),
        ("front", "ccw", False, True),
        ("front_and_back", "ccw", False, False),
        ("none", "cw", True, True),
        ("back", "cw", False, True),
        ("front", "cw", True, False),
        ("front_and_back", "cw", False, False),
    ],
)
def test_face_culling(cull_face: str, front_face: str, ccw_visible: bool, cw_visible: bool) -> None:
    ccw_quad = obj(rect(-1, -1, 0, 1, ccw=True), color=RED)  # left half
    cw_quad = obj(rect(0, -1, 1, 1, ccw=False), color=GREEN)  # right half
    result = render(ortho_scene([ccw_quad, cw_quad], cull_face=cull_face, front_face=front_face))
    assert bool(np.all(result.object_id[:, :4] == 0)) is ccw_visible
    assert bool(np.all(result.object_id[:, :4] == -1)) is not ccw_visible
    assert bool(np.all(result.object_id[:, 4:] == 1)) is cw_visible
    assert bool(np.all(result.object_id[:, 4:] == -1)) is not cw_visible


def test_culling_uses_screen_winding_not_the_normal() -> None:
    # a counter-clockwise quad whose normal points away is still front-facing
    mesh = rect(-1, -1, 1, 1)
    mesh["normals"] = [[0, 0, -1]] * 4
    assert covered(render(ortho_scene([obj(mesh)], cull_face="back"))).all()
    assert not covered(render(ortho_scene([obj(mesh)], cull_face="front"))).any()


def test_mirroring_transform_flips_facing() -> None:
    # scale x by -1 turns a counter-clockwise quad clockwise on screen
    quad = obj(rect(-1, -1, 1, 1), transform=[{"scale": [-1, 1, 1]}])
    assert not covered(render(ortho_scene([quad], cull_face="back"))).any()
    assert covered(render(ortho_scene([quad], cull_face="front"))).all()


# ---------------------------------------------------------------- id buffers


def test_object_and_triangle_ids() -> None:
    left = obj(rect(-1, -1, 0, 1), color=RED)  # pixels x 0..3 (window x 0..4)
    right_tri = obj({"positions": [[0.25, -0.5, 0], [0.75, -0.5, 0], [0.5, 0.5, 0]],
                     "normals": [[0, 0, 1]] * 3, "indices": [[0, 1, 2]]}, color=GREEN)
    result = render(ortho_scene([left, right_tri]))
    oid, tid = result.object_id, result.triangle_id
    assert oid.dtype == np.int32 and tid.dtype == np.int32
    assert np.all(oid[:, :4] == 0)
    # the quad's triangles: (0,1,2) below the diagonal from window (0,0) to (4,8), (0,2,3) above.
    # pixel (x, y) center (x + 0.5, y + 0.5): below where y + 0.5 < 2 (x + 0.5)
    for x in range(4):
        for y in range(8):
            expected = 0 if y + 0.5 < 2 * (x + 0.5) else 1
            assert tid[7 - y, x] == expected, (x, y)
    # the right triangle covers window x 5..7, y 2..6 roughly; its pixels are object 1, triangle 0
    right = oid[:, 4:]
    assert set(np.unique(right).tolist()) == {-1, 1}
    assert np.all(tid[:, 4:][right == 1] == 0)
    assert np.all(tid[oid == -1] == -1)
    # what the ids say is what the image shows
    assert np.all(result.image[oid == 0] == [255, 0, 0])
    assert np.all(result.image[oid == 1] == [0, 255, 0])
    assert np.all(result.image[oid == -1] == [0, 0, 0])
    # the top and bottom rows of the right half are background
    assert np.all(oid[0, 4:] == -1) and np.all(oid[7, 4:] == -1)


def test_ids_name_the_visible_object_and_keep_scene_indices() -> None:
    hidden = obj(rect(-1, -1, 1, 1, z=-1.0), color=BLUE)  # behind
    invisible = obj(rect(-1, -1, 1, 1, z=2.0), color=RED, visible=False)  # nearest, but not drawn
    front = obj(rect(-1, -1, 1, 1, z=0.0), color=GREEN)
    result = render(ortho_scene([hidden, invisible, front]))
    assert np.all(result.object_id == 2)  # index into scene.objects, the invisible one counted
    assert np.all(result.image == [0, 255, 0])


def test_triangle_ids_of_a_clipped_triangle_are_the_original_index() -> None:
    scene = parse_scene({
        "format": "lightlab-scene/1",
        "viewport": {"width": 8, "height": 8},
        "lighting": False,
        "objects": [{"mesh": {"primitive": "plane", "width": 200, "depth": 200},
                     "transform": [{"translate": [0, -1, 0]}]}],
    })
    tid = render(scene).triangle_id
    assert set(np.unique(tid).tolist()) <= {-1, 0, 1}
    assert set(np.unique(tid[4:]).tolist()) == {0, 1}


def test_coverage_id_combines_object_and_triangle() -> None:
    a = obj(rect(-1, -1, 0, 1))
    b = obj(rect(0, -1, 1, 1))
    result = render(ortho_scene([a, b]))
    cid = result.coverage_id()
    assert cid.dtype == np.int64
    assert len(np.unique(cid).tolist()) == 4  # 2 objects x 2 triangles, no background
    np.testing.assert_array_equal(cid >> 32, result.object_id)


# ---------------------------------------------------------------- viewport and orientation


def test_non_square_viewport_perspective_aspect() -> None:
    # 16 x 8, fovy 90, a unit square at distance 1: y_ndc = +-0.5 -> rows 2..5 (4 rows);
    # x_ndc = +-0.5 / aspect 2 = +-0.25 -> window x 6..10 -> 4 columns. Square pixels stay square.
    scene = parse_scene({
        "format": "lightlab-scene/1",
        "viewport": {"width": 16, "height": 8},
        "camera": {"eye": [0, 0, 1], "fovy": 90},
        "lighting": False,
        "objects": [{"mesh": rect(-0.5, -0.5, 0.5, 0.5)}],
    })
    result = render(scene)
    assert result.image.shape == (8, 16, 3) and result.depth.shape == (8, 16)
    assert result.object_id.shape == (8, 16) and result.triangle_id.shape == (8, 16)
    ys, xs = np.nonzero(covered(result))
    assert sorted(set(ys.tolist())) == [2, 3, 4, 5]
    assert sorted(set(xs.tolist())) == [6, 7, 8, 9]
    assert len(ys) == 16


def test_non_square_viewport_ortho() -> None:
    # ortho [-1,1]^2 stretched over 6 x 3: the quad [0,1] x [0,1] covers x 3..5 and y (up) 1.5..3
    result = render(ortho_scene([obj(rect(0, 0, 1, 1))], width=6, height=3))
    assert result.image.shape == (3, 6, 3)
    expected = np.zeros((3, 6), dtype=bool)
    expected[0:2, 3:6] = True  # window rows y = 1 (center 1.5, on the bottom edge: in) and 2 -> image rows 1, 0
    np.testing.assert_array_equal(covered(result), expected)


def test_image_row_zero_is_the_top() -> None:
    # a quad over the upper half (world y > 0) shows in image rows 0..3 of 8
    result = render(ortho_scene([obj(rect(-1, 0, 1, 1), color=RED)]))
    assert np.all(result.image[:4] == [255, 0, 0])
    assert np.all(result.image[4:] == 0)
    # and a quad on the left half shows in columns 0..3
    result = render(ortho_scene([obj(rect(-1, -1, 0, 1), color=RED)]))
    assert np.all(result.image[:, :4] == [255, 0, 0]) and np.all(result.image[:, 4:] == 0)


def test_window_edges_on_pixel_centers_in_a_render() -> None:
    # ortho [-1, 1] over 8 pixels: world x = -0.75 is window x = 1 (a pixel corner) and world
    # x = -0.625 window x = 1.5 (a center). A quad from window 1.5 to 5.5 in x and y covers
    # pixels 1..4 in both: left/bottom in, right/top out.
    result = render(ortho_scene([obj(rect(-0.625, -0.625, 0.375, 0.375))]))
    expected = np.zeros((8, 8), dtype=bool)
    expected[7 - 4:7 - 0, 1:5] = True  # window y 1..4 -> image rows 6..3
    np.testing.assert_array_equal(covered(result), expected)


def _brute_force_cover(fixed: NDArray[np.int64], width: int, height: int) -> set[tuple[int, int, int]]:
    """Every pixel center tested against every edge function: the rule itself, slowly."""
    covered = set()
    py, px = np.mgrid[0:height, 0:width]
    cx, cy = px * 256 + 128, py * 256 + 128
    for t, tri in enumerate(fixed):
        area = (tri[1, 0] - tri[0, 0]) * (tri[2, 1] - tri[0, 1]) - (tri[2, 0] - tri[0, 0]) * (tri[1, 1] - tri[0, 1])
        if area == 0:
            continue
        v = tri if area > 0 else tri[[0, 2, 1]]
        inside = np.ones((height, width), dtype=bool)
        for i in range(3):
            (x0, y0), (x1, y1) = v[i], v[(i + 1) % 3]
            dx, dy = x1 - x0, y1 - y0
            e = dx * (cy - y0) - dy * (cx - x0)
            owns = dy < 0 or (dy == 0 and dx > 0)
            inside &= (e > 0) | ((e == 0) & owns)
        covered |= {(t, int(x), int(y)) for y, x in zip(*np.nonzero(inside), strict=True)}
    return covered


@pytest.mark.parametrize("seed", range(6))
def test_cover_equals_the_edge_function_rule_pixel_by_pixel(seed: int) -> None:
    """Random triangles, many with vertices on pixel centers or edges on the pixel grid, some
    degenerate or reaching past the viewport: `cover` finds exactly the brute-force pixel set."""
    rng = np.random.default_rng(seed)
    width, height = 23, 17
    n = 60
    on_grid = rng.integers(-4, 28, size=(n, 3, 2)) * 256 + 128  # vertices on pixel centers
    anywhere = rng.integers(-6 * 256, 30 * 256, size=(n, 3, 2))
    fixed = np.where(rng.random((n, 1, 1)) < 0.5, on_grid, anywhere).astype(np.int64)
    fixed[:5, 2] = fixed[:5, 1]  # degenerate
    frags = cover(fixed, width, height)
    got = {(int(t), int(x), int(y)) for t, x, y in zip(frags.triangle, frags.x, frags.y, strict=True)}
    assert len(got) == len(frags.triangle)  # no pixel twice for one triangle
    assert got == _brute_force_cover(fixed, width, height)


# ---------------------------------------------------------------- occlusion before coverage, Mesa's chunks


def test_hidden_triangles_are_those_behind_every_tile_they_touch() -> None:
    from lightlab.raster.depth import DepthBuffer

    buffer = DepthBuffer(32, 16, depth_test=True)
    covered = np.arange(16 * 16)  # the left half drawn at stored depth 1000 (columns 0..15)
    rows, cols = np.divmod(covered, 16)
    buffer.draw(rows * 32 + cols, np.zeros(len(covered), dtype=np.int64), np.full(len(covered), 1000))
    box = (np.array([2, 2, 2, 14, 20]), np.array([9, 9, 9, 17, 25]),  # columns first..last
           np.array([1, 1, 1, 3, 3]), np.array([6, 6, 6, 6, 6]))  # rows first..last
    nearest = np.array([1001, 1000, 999, 5000, 5000])
    # behind the stored depth everywhere it could be: hidden; at the same depth or in front: kept
    # (an earlier triangle at equal depth would still win); over the undrawn half: kept
    assert buffer.hidden(nearest, box).tolist() == [True, False, False, False, False]


def test_draw_module_chunks_are_segments_of_341_triangles() -> None:
    from lightlab.raster.primitives import SEGMENT_TRIANGLES, through_pipeline

    m = 1100  # one draw of 1100 triangles over 3300 vertices, each triangle its own vertices
    corners = np.arange(3 * m).reshape(m, 3)
    outside = np.zeros(3 * m, dtype=np.bool_)
    outside[3 * 700] = True  # a vertex of triangle 700: its segment, triangles 682..1022, goes through
    pipeline = through_pipeline(corners, np.zeros(m, dtype=np.int64), outside)
    assert np.flatnonzero(pipeline).tolist() == list(range(2 * SEGMENT_TRIANGLES, 3 * SEGMENT_TRIANGLES))
    # a small draw is fetched whole, as its index range: an unused vertex outside counts too
    small = np.array([[0, 1, 2], [2, 3, 0]])
    unused_outside = np.array([False, False, False, False, True, False])
    assert through_pipeline(np.array([[0, 1, 2], [2, 3, 5]]), np.zeros(2, dtype=np.int64), unused_outside).all()
    assert not through_pipeline(small, np.zeros(2, dtype=np.int64), unused_outside).any()

"""The reference computes what Mesa computes, bit for bit, where Mesa's float32 arithmetic decides a
pixel (transforms32, raster/viewport, raster/clipping, raster/depth, lighting.spot_cosine32).

Beyond the corpus (tests/test_conformance.py, images and depth buffers of every scene), these tests
read Mesa's own numbers: its matrices (glGetFloatv), and which triangle covers each pixel with
what stored depth for random triangles and a dense sphere, drawn with one flat color per triangle
so that the image names the triangle exactly.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from lightlab.raster.depth import DEPTH_MAX
from lightlab.renderers import RendererUnavailable
from lightlab.renderers.opengl import render_opengl_buffers
from lightlab.renderers.reference import render
from lightlab.scene import Scene, parse_scene
from lightlab.transforms import frustum_bounds, view_matrix
from lightlab.transforms32 import modelview32, projection32


@pytest.fixture(scope="module")
def gl() -> Any:
    """PyOpenGL's GL module with a current OSMesa context (skipped where OSMesa is missing, never in CI)."""
    from lightlab.renderers import opengl

    try:
        GL, _ = opengl._make_current(8, 8)
    except RendererUnavailable as exc:
        if os.environ.get("CI"):
            pytest.fail(f"the opengl renderer must run in CI: {exc}")
        pytest.skip(f"the opengl renderer is unavailable here: {exc}")
    return GL


def random_ops(rng: np.random.Generator) -> list[dict[str, list[float]]]:
    """Transform ops as a scene writes them: some round, some not, some axis-aligned rotations."""
    ops: list[dict[str, list[float]]] = []
    for _ in range(int(rng.integers(0, 5))):
        kind = int(rng.integers(0, 3))
        if kind == 0:
            ops.append({"translate": np.round(rng.uniform(-3, 3, 3), int(rng.integers(0, 4))).tolist()})
        elif kind == 1:
            axis = rng.uniform(-1, 1, 3)
            axis[rng.random(3) < 0.4] = 0
            if not axis.any():
                axis[int(rng.integers(0, 3))] = 1
            ops.append({"rotate": [float(np.round(rng.uniform(-180, 180), int(rng.integers(0, 3)))), *axis.tolist()]})
        else:
            ops.append({"scale": rng.uniform(0.2, 3, 3).tolist()})
    return ops


def test_matrices_are_mesas_bit_for_bit(gl: Any) -> None:
    from lightlab.renderers.opengl import _apply_ops

    rng = np.random.default_rng(15)
    for trial in range(60):
        camera: dict[str, Any] = {"eye": rng.uniform(-6, 6, 3).tolist(), "fovy": float(rng.uniform(10, 120)),
                                  "near": float(rng.uniform(0.01, 1)), "far": float(rng.uniform(5, 500))}
        if trial % 2 == 0:
            camera = {"projection": "ortho", "eye": [1, 2, 5], "left": -float(rng.uniform(1, 4)),
                      "top": float(rng.uniform(1, 4))}
        scene = parse_scene({"format": "lightlab-scene/1", "camera": camera, "objects": [
            {"mesh": {"primitive": "cube"}, "transform": random_ops(rng)}],
            "viewport": {"width": int(rng.integers(1, 2049)), "height": int(rng.integers(1, 2049))}})
        gl.glMatrixMode(gl.GL_PROJECTION)
        gl.glLoadIdentity()
        cam = scene.camera
        if camera.get("projection") == "ortho":
            gl.glOrtho(cam.left, cam.right, cam.bottom, cam.top, cam.near, cam.far)  # type: ignore[union-attr]
        else:
            gl.glFrustum(*frustum_bounds(scene))
        projection = np.asarray(gl.glGetFloatv(gl.GL_PROJECTION_MATRIX), dtype=np.float32).T
        gl.glMatrixMode(gl.GL_MODELVIEW)
        gl.glLoadIdentity()
        gl.glMultMatrixd(view_matrix(scene).T)
        _apply_ops(gl, scene.objects[0].transform)
        modelview = np.asarray(gl.glGetFloatv(gl.GL_MODELVIEW_MATRIX), dtype=np.float32).T
        np.testing.assert_array_equal(projection32(scene), projection, err_msg=f"trial {trial}")
        np.testing.assert_array_equal(modelview32(scene, scene.objects[0].transform), modelview,
                                      err_msg=f"trial {trial}")


def id_scene(positions: NDArray[np.float64], width: int, height: int, camera: dict[str, Any]) -> Scene:
    """Triangles (t, 3, 3) drawn unlit and flat, each in its own color: its index + 1 in 8-bit RGB."""
    t = len(positions)
    ids = np.arange(1, t + 1)
    rgb = np.stack([ids >> 16, (ids >> 8) & 255, ids & 255], axis=1) / 255.0
    colors = np.concatenate([np.repeat(rgb, 3, axis=0), np.ones((3 * t, 1))], axis=1)
    return parse_scene({
        "format": "lightlab-scene/1", "viewport": {"width": width, "height": height}, "camera": camera,
        "lighting": False, "shade_model": "flat",
        "objects": [{"mesh": {"positions": positions.reshape(-1, 3).tolist(), "normals": [[0, 0, 1]] * (3 * t),
                              "colors": colors.tolist(), "indices": np.arange(3 * t).reshape(-1, 3).tolist()}}],
    })


def check_ids_and_depth(scene: Scene) -> None:
    """Mesa's triangle and stored depth at every pixel equal the reference's."""
    image, depth = render_opengl_buffers(scene)
    mesa_triangle = (image[..., 0].astype(np.int64) << 16 | image[..., 1].astype(np.int64) << 8 | image[..., 2]) - 1
    result = render(scene)
    differing = mesa_triangle != result.triangle_id
    assert not differing.any(), f"{int(differing.sum())} pixels covered by another triangle than in Mesa"
    stored = np.rint(result.depth * DEPTH_MAX).astype(np.int64)
    assert np.array_equal(stored, depth), f"{int((stored != depth).sum())} stored depths differ from Mesa's"


@pytest.mark.usefixtures("gl")
@pytest.mark.parametrize(("width", "height", "projection"), [(300, 200, "perspective"), (97, 33, "ortho"),
                                                             (640, 480, "perspective"), (5, 300, "perspective")])
def test_random_sloped_triangles_cover_and_store_what_mesa_does(width: int, height: int, projection: str) -> None:
    # Some cross the viewport's edges or the near plane: Mesa clips those (all six planes).
    rng = np.random.default_rng(width * height)
    centers = rng.uniform([-3, -3, -8], [3, 3, 2], (400, 1, 3))
    positions = centers + rng.uniform(-1.5, 1.5, (400, 3, 3))
    camera: dict[str, Any] = ({"near": 0.5, "far": 20} if projection == "perspective"
                              else {"projection": "ortho", "left": -4, "right": 4, "bottom": -3, "top": 3})
    check_ids_and_depth(id_scene(positions, width, height, camera))


@pytest.mark.usefixtures("gl")
def test_dense_sphere_at_1024x768_covers_what_mesa_does() -> None:
    # 256 x 128 cells: at x near 1000 a float32 ulp is 1/30 of a subpixel, so snapping float64
    # coordinates put a few pixels on the neighboring triangle.
    slices, stacks = 256, 128
    i, j = np.meshgrid(np.arange(stacks + 1), np.arange(slices + 1), indexing="ij")
    phi, theta = np.pi * i / stacks, 2 * np.pi * j / slices
    grid = np.stack([np.sin(phi) * np.sin(theta), np.cos(phi), np.sin(phi) * np.cos(theta)], axis=-1) * 1.6
    a, b = grid[:-1, :-1].reshape(-1, 3), grid[1:, :-1].reshape(-1, 3)
    c, d = grid[1:, 1:].reshape(-1, 3), grid[:-1, 1:].reshape(-1, 3)
    positions = np.concatenate([np.stack([a, b, d], axis=1), np.stack([d, b, c], axis=1)])
    check_ids_and_depth(id_scene(positions, 1024, 768, {"fovy": 2 * math.degrees(math.atan(0.45))}))

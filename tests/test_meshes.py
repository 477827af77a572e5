"""The four primitives against docs/primitives.md's formulas, inline meshes, shipped assets and mesh files."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import trimesh
from numpy.typing import NDArray

from lightlab.meshes import AssetError, AssetLibrary, Mesh, build_mesh, load_mesh_file
from lightlab.meshes import primitives as prim
from lightlab.renderers.reference import render
from lightlab.scene import SceneError, parse_scene

F64 = NDArray[np.float64]


def geometric_normals(mesh: Mesh) -> F64:
    """(b - a) x (c - a) of every triangle: (m, 3)."""
    tri = mesh.positions[mesh.indices]
    return np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])


def assert_outward(mesh: Mesh, center_of: F64 | None = None) -> None:
    """Every non-degenerate triangle faces outward: its geometric normal points the way of the
    vertex normals and (where given) away from `center_of` (the per-triangle inner center)."""
    g = geometric_normals(mesh)
    area = np.linalg.norm(g, axis=1)
    ok = area > 1e-12
    assert ok.sum() == len(g), "no primitive triangle should be degenerate"
    vertex_normal = mesh.normals[mesh.indices].sum(axis=1)
    assert np.all(np.einsum("ij,ij->i", g, vertex_normal) > 0)
    if center_of is not None:
        centroid = mesh.positions[mesh.indices].mean(axis=1)
        assert np.all(np.einsum("ij,ij->i", g, centroid - center_of) > 0)


def assert_unit_normals(mesh: Mesh) -> None:
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-12)


def assert_valid_indices(mesh: Mesh) -> None:
    assert mesh.indices.dtype == np.int64
    assert mesh.indices.min() >= 0 and mesh.indices.max() < mesh.vertex_count


# ---------------------------------------------------------------- sphere


@pytest.mark.parametrize(("slices", "stacks"), [(3, 2), (4, 2), (8, 4), (32, 16), (5, 7)])
def test_sphere_counts(slices: int, stacks: int) -> None:
    m = prim.sphere(1.0, slices, stacks)
    assert m.vertex_count == (stacks + 1) * (slices + 1)
    assert m.triangle_count == 2 * slices * (stacks - 1)
    assert_valid_indices(m)


def test_sphere_first_triangles_slices4_stacks2() -> None:
    # v(i, j) = i * 5 + j. Stack 0 (the north cap) emits only (d, b, c); stack 1 = stacks - 1
    # (the south cap) emits only (a, b, d).
    # i = 0, j: a = j, b = 5 + j, c = 6 + j, d = j + 1 -> (d, b, c) = (j+1, 5+j, 6+j)
    # i = 1, j: a = 5 + j, b = 10 + j, c = 11 + j, d = 6 + j -> (a, b, d) = (5+j, 10+j, 6+j)
    m = prim.sphere(1.0, 4, 2)
    expected = [[1, 5, 6], [2, 6, 7], [3, 7, 8], [4, 8, 9],
                [5, 10, 6], [6, 11, 7], [7, 12, 8], [8, 13, 9]]
    np.testing.assert_array_equal(m.indices, expected)


def test_sphere_middle_stack_emits_both_triangles_in_order() -> None:
    # slices 3, stacks 3: v(i, j) = 4i + j. Stack 1 cell j = 0: a=4, b=8, c=9, d=5
    # -> (a, b, d) = (4, 8, 5) then (d, b, c) = (5, 8, 9)
    m = prim.sphere(1.0, 3, 3)
    assert m.triangle_count == 12
    # stack 0: (1,4,5), (2,5,6), (3,6,7); then stack 1 starts at triangle 3
    np.testing.assert_array_equal(m.indices[:3], [[1, 4, 5], [2, 5, 6], [3, 6, 7]])
    np.testing.assert_array_equal(m.indices[3:5], [[4, 8, 5], [5, 8, 9]])
    # stack 2 (south cap), j = 0: a = 8, b = 12, d = 9 -> (8, 12, 9)
    np.testing.assert_array_equal(m.indices[9], [8, 12, 9])


def test_sphere_vertex_positions() -> None:
    r = 2.0
    m = prim.sphere(r, 4, 2)
    # v(0, j): phi = 0 -> the north pole (0, 1, 0) * r for every j
    for j in range(5):
        np.testing.assert_allclose(m.positions[j], [0, 2, 0], atol=1e-12)
    # v(1, 0): phi = 90, theta = 0: normal (sin90 sin0, cos90, sin90 cos0) = (0, 0, 1)
    np.testing.assert_allclose(m.positions[5], [0, 0, 2], atol=1e-12)
    # v(1, 1): theta = 90 -> (1, 0, 0); v(1, 2): theta = 180 -> (0, 0, -1); v(1, 3): (-1, 0, 0)
    np.testing.assert_allclose(m.positions[6], [2, 0, 0], atol=1e-12)
    np.testing.assert_allclose(m.positions[7], [0, 0, -2], atol=1e-12)
    np.testing.assert_allclose(m.positions[8], [-2, 0, 0], atol=1e-12)
    # v(1, 4): theta = 360: the seam repeats v(1, 0)
    np.testing.assert_allclose(m.positions[9], [0, 0, 2], atol=1e-12)
    # v(2, *): the south pole
    np.testing.assert_allclose(m.positions[10], [0, -2, 0], atol=1e-12)
    # normal = position / radius
    np.testing.assert_allclose(m.normals, m.positions / r, atol=1e-15)


def test_sphere_general_vertex() -> None:
    # slices 8, stacks 4, v(1, 1) = 1 * 9 + 1 = 10: phi = 45, theta = 45
    # normal = (sin45 sin45, cos45, sin45 cos45) = (0.5, 0.7071, 0.5)
    m = prim.sphere(3.0, 8, 4)
    np.testing.assert_allclose(m.normals[10], [0.5, math.sqrt(0.5), 0.5], atol=1e-12)
    np.testing.assert_allclose(m.positions[10], [1.5, 3 * math.sqrt(0.5), 1.5], atol=1e-12)


@pytest.mark.parametrize(("slices", "stacks"), [(3, 2), (8, 4), (16, 9)])
def test_sphere_faces_outward_with_unit_normals(slices: int, stacks: int) -> None:
    m = prim.sphere(1.5, slices, stacks)
    assert_outward(m, center_of=np.zeros(3))
    assert_unit_normals(m)


# ---------------------------------------------------------------- cube


def test_cube_counts_and_exact_vertices() -> None:
    m = prim.cube(2.0)  # h = 1
    assert m.vertex_count == 24 and m.triangle_count == 12
    expected = [
        # +x
        (1, -1, 1), (1, -1, -1), (1, 1, -1), (1, 1, 1),
        # -x
        (-1, -1, -1), (-1, -1, 1), (-1, 1, 1), (-1, 1, -1),
        # +y
        (-1, 1, 1), (1, 1, 1), (1, 1, -1), (-1, 1, -1),
        # -y
        (-1, -1, -1), (1, -1, -1), (1, -1, 1), (-1, -1, 1),
        # +z
        (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1),
        # -z
        (1, -1, -1), (-1, -1, -1), (-1, 1, -1), (1, 1, -1),
    ]
    np.testing.assert_array_equal(m.positions, expected)
    face_normals = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    np.testing.assert_array_equal(m.normals, np.repeat(face_normals, 4, axis=0))


def test_cube_triangles() -> None:
    m = prim.cube(1.0)
    # per face with first vertex f = 0, 4, ..., 20: (f, f+1, f+2), (f, f+2, f+3)
    expected = [[f + k for k in t] for f in range(0, 24, 4) for t in ((0, 1, 2), (0, 2, 3))]
    np.testing.assert_array_equal(m.indices, expected)
    np.testing.assert_array_equal(m.indices[:4], [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])


def test_cube_size_scales_half_extent() -> None:
    m = prim.cube(3.0)
    np.testing.assert_array_equal(m.positions[0], [1.5, -1.5, 1.5])
    assert float(np.abs(m.positions).max()) == 1.5


def test_cube_faces_outward_with_unit_normals() -> None:
    m = prim.cube(1.0)
    assert_outward(m, center_of=np.zeros(3))
    assert_unit_normals(m)
    # the geometric normal of each triangle is exactly its face normal direction
    g = geometric_normals(m)
    g = g / np.linalg.norm(g, axis=1, keepdims=True)
    np.testing.assert_allclose(g, m.normals[m.indices[:, 0]], atol=1e-15)


# ---------------------------------------------------------------- plane


@pytest.mark.parametrize(("nx", "nz"), [(1, 1), (2, 1), (3, 5), (16, 16)])
def test_plane_counts(nx: int, nz: int) -> None:
    m = prim.plane(2.0, 2.0, nx, nz)
    assert m.vertex_count == (nx + 1) * (nz + 1)
    assert m.triangle_count == 2 * nx * nz
    assert_valid_indices(m)


def test_plane_exact_vertices_and_triangles() -> None:
    # width 2, depth 4, nx 2, nz 1: x = -1 + 2i/2 = -1, 0, 1; z = -2 + 4k = -2, 2
    m = prim.plane(2.0, 4.0, 2, 1)
    np.testing.assert_array_equal(
        m.positions, [[-1, 0, -2], [0, 0, -2], [1, 0, -2], [-1, 0, 2], [0, 0, 2], [1, 0, 2]]
    )
    np.testing.assert_array_equal(m.normals, [[0, 1, 0]] * 6)
    # v(k, i) = 3k + i. cell (0, 0): a=0, b=3, c=4, d=1 -> (0,3,4), (0,4,1)
    # cell (0, 1): a=1, b=4, c=5, d=2 -> (1,4,5), (1,5,2)
    np.testing.assert_array_equal(m.indices, [[0, 3, 4], [0, 4, 1], [1, 4, 5], [1, 5, 2]])


def test_plane_row_major_over_k_then_i() -> None:
    # nx 1, nz 2: v(k, i) = 2k + i. cells (0,0): (0,2,3), (0,3,1); (1,0): (2,4,5), (2,5,3)
    m = prim.plane(1.0, 1.0, 1, 2)
    np.testing.assert_array_equal(m.indices, [[0, 2, 3], [0, 3, 1], [2, 4, 5], [2, 5, 3]])
    np.testing.assert_allclose(m.positions[:, 2], [-0.5, -0.5, 0, 0, 0.5, 0.5])


def test_plane_faces_plus_y() -> None:
    m = prim.plane(3.0, 1.0, 4, 3)
    g = geometric_normals(m)
    assert np.all(g[:, 1] > 0) and np.allclose(g[:, [0, 2]], 0)
    assert_unit_normals(m)


# ---------------------------------------------------------------- torus


@pytest.mark.parametrize(("sides", "rings"), [(3, 3), (16, 32), (5, 7)])
def test_torus_counts(sides: int, rings: int) -> None:
    m = prim.torus(0.7, 0.3, sides, rings)
    assert m.vertex_count == (rings + 1) * (sides + 1)
    assert m.triangle_count == 2 * rings * sides
    assert_valid_indices(m)


def test_torus_exact_vertices_and_first_triangles() -> None:
    R, r = 1.0, 0.25
    m = prim.torus(R, r, 4, 4)
    # v(i, j) = 5i + j. v(0, 0): u = 0, v = 0: normal (cos0 sin0, sin0, cos0 cos0) = (0, 0, 1),
    # position (0, 0, R) + r * (0, 0, 1) = (0, 0, 1.25)
    np.testing.assert_allclose(m.positions[0], [0, 0, 1.25], atol=1e-12)
    np.testing.assert_allclose(m.normals[0], [0, 0, 1], atol=1e-12)
    # v(0, 1): v = 90: normal (0, 1, 0), position (0, 0.25, 1)
    np.testing.assert_allclose(m.positions[1], [0, 0.25, 1], atol=1e-12)
    # v(0, 2): v = 180: normal (0, 0, -1), position (0, 0, 0.75) (the inner equator)
    np.testing.assert_allclose(m.positions[2], [0, 0, 0.75], atol=1e-12)
    # v(1, 0): u = 90: normal (sin90, 0, cos90) = (1, 0, 0), position (1.25, 0, 0)
    np.testing.assert_allclose(m.positions[5], [1.25, 0, 0], atol=1e-12)
    # v(1, 3): u = 90, v = 270: normal (0, -1, 0), position (1, -0.25, 0)
    np.testing.assert_allclose(m.positions[8], [1, -0.25, 0], atol=1e-12)
    # cell (0, 0): a=0, b=5, c=6, d=1 -> (0,5,6), (0,6,1); cell (0, 1): (1,6,7), (1,7,2)
    np.testing.assert_array_equal(m.indices[:4], [[0, 5, 6], [0, 6, 1], [1, 6, 7], [1, 7, 2]])
    # cell (1, 0) comes after the 4 cells of ring 0: (5, 10, 11), (5, 11, 6)
    np.testing.assert_array_equal(m.indices[8:10], [[5, 10, 11], [5, 11, 6]])


@pytest.mark.parametrize(("sides", "rings"), [(3, 3), (3, 8), (8, 12), (16, 32)])
def test_torus_faces_outward_with_unit_normals(sides: int, rings: int) -> None:
    R = 0.7
    m = prim.torus(R, 0.3, sides, rings)
    assert_outward(m)
    if rings < 8:
        return  # too coarse for the nearest point of the circle to stand in for the tube center
    # and away from the tube's center circle: the nearest point of the circle to each centroid
    centroid = m.positions[m.indices].mean(axis=1)
    radial = centroid * np.array([1.0, 0.0, 1.0])
    tube_center = R * radial / np.linalg.norm(radial, axis=1, keepdims=True)
    g = geometric_normals(m)
    assert np.all(np.einsum("ij,ij->i", g, centroid - tube_center) > 0)
    assert_unit_normals(m)


def test_torus_normal_is_offset_direction() -> None:
    m = prim.torus(0.7, 0.3, 8, 8)
    i, j = np.meshgrid(np.arange(9), np.arange(9), indexing="ij")
    u = (2 * np.pi * i / 8).reshape(-1)
    center = np.stack([0.7 * np.sin(u), np.zeros_like(u), 0.7 * np.cos(u)], axis=-1)
    np.testing.assert_allclose((m.positions - center) / 0.3, m.normals, atol=1e-12)
    assert j.shape == (9, 9)


# ---------------------------------------------------------------- build_mesh: specs, inline, assets


def scene_with_mesh(mesh: dict[str, Any]) -> Any:
    return parse_scene({"format": "lightlab-scene/1", "objects": [{"mesh": mesh}]})


@pytest.mark.parametrize(
    ("spec", "vertices", "triangles"),
    [
        ({"primitive": "sphere"}, 17 * 33, 2 * 32 * 15),  # defaults slices 32, stacks 16
        ({"primitive": "cube"}, 24, 12),
        ({"primitive": "plane"}, 4, 2),  # defaults nx = nz = 1
        ({"primitive": "torus"}, 33 * 17, 2 * 32 * 16),  # defaults rings 32, sides 16
        ({"primitive": "sphere", "slices": 5, "stacks": 3, "radius": 2}, 4 * 6, 2 * 5 * 2),
    ],
)
def test_build_mesh_from_primitive_specs(spec: dict[str, Any], vertices: int, triangles: int) -> None:
    mesh = build_mesh(scene_with_mesh(spec).objects[0].mesh)
    assert mesh.vertex_count == vertices and mesh.triangle_count == triangles
    assert mesh.colors is None


def test_build_mesh_primitive_defaults_match_spec() -> None:
    np.testing.assert_array_equal(build_mesh(scene_with_mesh({"primitive": "cube"}).objects[0].mesh).positions,
                                  prim.cube(1.0).positions)
    plane = build_mesh(scene_with_mesh({"primitive": "plane"}).objects[0].mesh)
    np.testing.assert_array_equal(plane.positions, [[-1, 0, -1], [1, 0, -1], [-1, 0, 1], [1, 0, 1]])
    torus = build_mesh(scene_with_mesh({"primitive": "torus"}).objects[0].mesh)
    np.testing.assert_allclose(torus.positions[0], [0, 0, 1.0])  # 0.7 + 0.3 along +z


def test_build_mesh_inline() -> None:
    spec = {
        "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]],
        "normals": [[0, 0, 2], [0, 0, 1], [0, 0, 1], [0, 0, 1]],
        "indices": [[0, 1, 2], [2, 1, 3]],
        "colors": [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1], [1, 1, 1, 0.5]],
    }
    mesh = build_mesh(scene_with_mesh(spec).objects[0].mesh)
    np.testing.assert_array_equal(mesh.positions, spec["positions"])
    np.testing.assert_array_equal(mesh.normals, spec["normals"])  # not normalized: that is the scene's choice
    np.testing.assert_array_equal(mesh.indices, spec["indices"])
    assert mesh.colors is not None
    np.testing.assert_array_equal(mesh.colors, spec["colors"])
    assert mesh.positions.dtype == np.float64 and mesh.indices.dtype == np.int64


def test_build_mesh_inline_without_triangles_or_colors() -> None:
    spec = {"positions": [[0, 0, 0]], "normals": [[0, 0, 1]], "indices": []}
    mesh = build_mesh(scene_with_mesh(spec).objects[0].mesh)
    assert mesh.vertex_count == 1 and mesh.triangle_count == 0 and mesh.colors is None
    assert mesh.indices.shape == (0, 3)


@pytest.mark.parametrize(("name", "triangles"), [("teapot", 4096), ("gem", 80)])
def test_shipped_assets(name: str, triangles: int) -> None:
    mesh = build_mesh(scene_with_mesh({"asset": name}).objects[0].mesh)
    assert mesh.triangle_count == triangles
    assert_valid_indices(mesh)
    assert np.all(np.isfinite(mesh.positions)) and np.all(np.isfinite(mesh.normals))
    # y-up, centered, largest extent 2 (both assets are generated that way)
    lo, hi = mesh.positions.min(axis=0), mesh.positions.max(axis=0)
    assert float((hi - lo).max()) == pytest.approx(2.0, abs=1e-6)
    np.testing.assert_allclose(lo + hi, 0.0, atol=1e-6)


def test_gem_normals_are_unit() -> None:
    # gem.obj has no vertex normals on purpose: the loader computes them
    assert_unit_normals(build_mesh(scene_with_mesh({"asset": "gem"}).objects[0].mesh))


def obj_vertex_normals(text: str) -> F64:
    return np.array([[float(x) for x in line.split()[1:4]] for line in text.splitlines() if line.startswith("vn ")])


def test_teapot_uses_the_normals_in_its_file() -> None:
    from lightlab.meshes.assets import SHIPPED_DIR

    mesh = build_mesh(scene_with_mesh({"asset": "teapot"}).objects[0].mesh)
    file_normals = obj_vertex_normals((SHIPPED_DIR / "teapot.obj").read_text(encoding="utf-8"))
    assert file_normals.shape == (2592, 3)
    # docs/primitives.md: a mesh is vertices with (position, normal); a file that has normals keeps them
    np.testing.assert_allclose(mesh.normals, file_normals, atol=1e-6)


def test_teapot_normals_are_unit() -> None:
    # the lid knob's top and the bottom center vertices get (0, 0, 0) and are then never lit
    assert_unit_normals(build_mesh(scene_with_mesh({"asset": "teapot"}).objects[0].mesh))


def test_load_mesh_file_keeps_obj_vertex_normals() -> None:
    text = "\n".join([
        "v 0 0 0", "v 1 0 0", "v 0 1 0",
        "vn 0 0 1", "vn 0.6 0 0.8", "vn 0 0.6 0.8",
        "f 1//1 2//2 3//3", "",
    ])
    mesh = load_mesh_file(text.encode(), "obj")
    np.testing.assert_allclose(mesh.normals, np.array([[0, 0, 1], [0.6, 0, 0.8], [0, 0.6, 0.8]]), atol=1e-9)


def test_gem_is_closed_and_outward() -> None:
    mesh = build_mesh(scene_with_mesh({"asset": "gem"}).objects[0].mesh)
    assert mesh.triangle_count == 80
    g = geometric_normals(mesh)
    centroid = mesh.positions[mesh.indices].mean(axis=1)
    center = mesh.positions.mean(axis=0)
    assert np.all(np.einsum("ij,ij->i", g, centroid - center) > 0)


def test_unknown_asset_is_a_scene_error_naming_the_shipped_ones() -> None:
    scene = parse_scene({"format": "lightlab-scene/1", "objects": [{"mesh": {"asset": "no-such-mesh"}}]})
    with pytest.raises(SceneError) as info:
        render(scene)
    assert info.value.path == "objects[0].mesh.asset"
    assert "no-such-mesh" in info.value.message
    assert "teapot" in info.value.message and "gem" in info.value.message
    with pytest.raises(SceneError) as info:
        build_mesh(scene.objects[0].mesh, path="objects[3].mesh")
    assert info.value.path == "objects[3].mesh.asset"


def test_asset_names_cannot_escape_the_asset_folder() -> None:
    for name in ("../cli", "../../pyproject", "/etc/passwd", "README"):
        scene = parse_scene({"format": "lightlab-scene/1", "objects": [{"mesh": {"asset": name}}]})
        with pytest.raises(SceneError):
            build_mesh(scene.objects[0].mesh)


def test_shipped_names() -> None:
    names = AssetLibrary().shipped_names()
    assert "teapot" in names and "gem" in names
    assert "README" not in names and "teapot.bpt" not in names


# ---------------------------------------------------------------- mesh files


def tetrahedron() -> Any:
    """A small closed mesh, outward counter-clockwise faces."""
    return trimesh.Trimesh(
        vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
        faces=[[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        process=False,
    )


def exported(kind: str) -> bytes:
    data = tetrahedron().export(file_type=kind)
    return data.encode() if isinstance(data, str) else bytes(data)


@pytest.mark.parametrize("kind", ["obj", "stl", "ply", "off", "glb"])
def test_load_mesh_file_formats(kind: str) -> None:
    mesh = load_mesh_file(exported(kind), kind)
    assert mesh.triangle_count == 4
    assert_valid_indices(mesh)
    # STL stores three corners per face (12 vertices), the others share the 4
    assert mesh.vertex_count == (12 if kind == "stl" else 4)
    corners = mesh.positions[mesh.indices]  # (4, 3, 3)
    assert {tuple(p) for p in corners.reshape(-1, 3).round(6).tolist()} == {
        (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)}
    # vertex normals computed (none of these exports carries any): unit, pointing outward
    assert_unit_normals(mesh)
    centroid = np.array([0.25, 0.25, 0.25])
    assert np.all(np.einsum("ij,ij->i", mesh.normals, mesh.positions - centroid) > 0)
    # winding kept: every face outward
    g = geometric_normals(mesh)
    assert np.all(np.einsum("ij,ij->i", g, corners.mean(axis=1) - centroid) > 0)


def test_load_mesh_file_vertex_normal_of_the_corner() -> None:
    # vertex 0 at the origin touches the three faces with normals -x, -y, -z (each with a
    # 90 deg corner there): its normal is unit(-1, -1, -1) whatever the weighting
    mesh = load_mesh_file(exported("off"), "off")
    s = 1 / math.sqrt(3)
    np.testing.assert_allclose(mesh.normals[0], [-s, -s, -s], atol=1e-9)


def test_load_mesh_file_accepts_dotted_and_upper_case_type() -> None:
    assert load_mesh_file(exported("obj"), ".OBJ").triangle_count == 4


@pytest.mark.parametrize("kind", ["obj", "stl", "ply", "off", "glb"])
@pytest.mark.parametrize("data", [b"garbage \x00\x01\xff not a mesh at all", b"", b"\x00" * 10])
def test_load_mesh_file_garbage_is_an_asset_error(kind: str, data: bytes) -> None:
    with pytest.raises(AssetError):
        load_mesh_file(data, kind)


def test_load_mesh_file_unsupported_type() -> None:
    with pytest.raises(AssetError, match="unsupported"):
        load_mesh_file(exported("obj"), "fbx")


def test_upload_round_trip(tmp_path: Any) -> None:
    library = AssetLibrary(upload_dir=tmp_path)
    ident, mesh = library.store_upload(exported("ply"), "ply")
    assert len(ident) == 64
    fresh = AssetLibrary(upload_dir=tmp_path)
    again = fresh.resolve(ident)
    np.testing.assert_array_equal(again.positions, mesh.positions)
    np.testing.assert_array_equal(again.indices, mesh.indices)
    np.testing.assert_array_equal(again.normals, mesh.normals)


@pytest.mark.parametrize("kind", ["ply", "glb"])
def test_load_mesh_file_vertex_colors(kind: str) -> None:
    tetra = tetrahedron()
    tetra.visual = trimesh.visual.ColorVisuals(tetra, vertex_colors=np.array(
        [[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [255, 255, 255, 51]], dtype=np.uint8))
    data = tetra.export(file_type=kind)
    mesh = load_mesh_file(data.encode() if isinstance(data, str) else bytes(data), kind)
    assert mesh.colors is not None
    # 8-bit colors scaled to [0, 1]: 51 / 255 = 0.2
    np.testing.assert_allclose(mesh.colors, np.array([[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1], [1, 1, 1, 0.2]]))


def test_load_mesh_file_without_colors_has_none() -> None:
    assert load_mesh_file(exported("off"), "off").colors is None


def test_concurrent_uploads_of_one_file_store_one_good_mesh(tmp_path: Path) -> None:
    """Two workers storing the same upload at once must not share a temporary file."""
    from concurrent.futures import ThreadPoolExecutor

    data = trimesh.creation.icosphere(subdivisions=2).export(file_type="ply")
    library = AssetLibrary(upload_dir=tmp_path)
    with ThreadPoolExecutor(max_workers=8) as pool:
        results = list(pool.map(lambda _: library.store_upload(data, "ply"), range(16)))
    ids = {ident for ident, _ in results}
    assert len(ids) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"{ids.pop()}.npz"]  # no temporary left
    fresh = AssetLibrary(upload_dir=tmp_path).resolve(results[0][0])
    assert fresh.triangle_count == 320

"""The generated mesh assets: the teapot from its Bezier patches and the low-poly gem (their generators are
scripts/gen_teapot.py and scripts/gen_gem.py, outside the installed package)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))

from gen_gem import GEM_PATH, gem
from gen_teapot import (
    BPT_PATH,
    OBJ_PATH,
    outward_patch_signs,
    read_bpt,
    tessellate,
    write_obj,
)

from lightlab.meshes.assets import SHIPPED_DIR

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@pytest.fixture(scope="module")
def patches() -> FloatArray:
    return read_bpt(BPT_PATH)


@pytest.fixture(scope="module")
def teapot(patches: FloatArray) -> tuple[FloatArray, FloatArray, IntArray]:
    return tessellate(patches, 8)


def parse_obj(path: Path) -> tuple[FloatArray, FloatArray, IntArray]:
    """Positions, normals and zero-based faces of an OBJ with `f a//a ...` or `f a b c` faces."""
    v: list[list[float]] = []
    vn: list[list[float]] = []
    f: list[list[int]] = []
    for line in path.read_text(encoding="utf-8").splitlines():
        parts = line.split()
        if not parts or parts[0].startswith("#"):
            continue
        if parts[0] == "v":
            v.append([float(x) for x in parts[1:4]])
        elif parts[0] == "vn":
            vn.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            corners = [p.split("/") for p in parts[1:]]
            assert len(corners) == 3
            assert all(len(c) == 1 or c[0] == c[-1] for c in corners)
            f.append([int(c[0]) - 1 for c in corners])
    return (
        np.array(v, dtype=np.float64).reshape(-1, 3),
        np.array(vn, dtype=np.float64).reshape(-1, 3),
        np.array(f, dtype=np.int64).reshape(-1, 3),
    )


def face_normals(positions: FloatArray, indices: IntArray) -> FloatArray:
    tri = positions[indices]
    return np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])


def test_bpt_has_32_bicubic_patches(patches: FloatArray) -> None:
    assert patches.shape == (32, 4, 4, 3)
    assert patches.dtype == np.float64
    # 306 control points in the original indexed data, 290 of them distinct.
    assert len(np.unique(patches.reshape(-1, 3), axis=0)) == 290
    lo, hi = patches.reshape(-1, 3).min(axis=0), patches.reshape(-1, 3).max(axis=0)
    np.testing.assert_allclose(lo, [-3.0, -2.0, 0.0])
    np.testing.assert_allclose(hi, [3.525, 2.0, 3.15])


def test_surface_bounding_box_in_original_coordinates(patches: FloatArray) -> None:
    # Undo nothing: evaluate densely in the z-up data and compare with the known extents.
    t = np.linspace(0.0, 1.0, 65)
    s = 1.0 - t
    basis = np.stack([s**3, 3 * t * s**2, 3 * t**2 * s, t**3], axis=-1)
    points = np.einsum("ui,vj,pijc->puvc", basis, basis, patches).reshape(-1, 3)
    lo, hi = points.min(axis=0), points.max(axis=0)
    np.testing.assert_allclose(lo, [-3.0, -2.0, 0.0], atol=0.1)
    np.testing.assert_allclose(hi, [3.44, 2.0, 3.15], atol=0.02)


@pytest.mark.parametrize("segments", [1, 3, 8])
def test_tessellation_counts(patches: FloatArray, segments: int) -> None:
    positions, normals, indices = tessellate(patches, segments)
    assert positions.shape == normals.shape == (32 * (segments + 1) ** 2, 3)
    assert indices.shape == (32 * segments * segments * 2, 3)
    assert positions.dtype == normals.dtype == np.float64
    assert indices.dtype == np.int64
    assert indices.min() == 0 and indices.max() == len(positions) - 1


def test_teapot_normals_are_finite_unit_vectors(
    teapot: tuple[FloatArray, FloatArray, IntArray],
) -> None:
    _, normals, _ = teapot
    assert np.all(np.isfinite(normals))
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-12)


def test_teapot_is_y_up_centred_and_fits_unit_cube(
    teapot: tuple[FloatArray, FloatArray, IntArray],
) -> None:
    positions, normals, _ = teapot
    lo, hi = positions.min(axis=0), positions.max(axis=0)
    np.testing.assert_allclose(lo + hi, 0.0, atol=1e-12)
    assert float((hi - lo).max()) == pytest.approx(2.0)
    extent = hi - lo
    assert extent[0] == pytest.approx(2.0)  # spout to handle along x
    assert (
        extent[1] < extent[2] < extent[0]
    )  # height 3.15 < depth 4 < length ~6.4 (data units)
    # the lid knob's top and the bottom centre: normals straight up and down
    np.testing.assert_allclose(
        normals[np.argmax(positions[:, 1])], [0, 1, 0], atol=1e-3
    )
    np.testing.assert_allclose(
        normals[np.argmin(positions[:, 1])], [0, -1, 0], atol=1e-3
    )


def test_teapot_winding_agrees_with_vertex_normals(
    teapot: tuple[FloatArray, FloatArray, IntArray],
) -> None:
    positions, normals, indices = teapot
    geometric = face_normals(positions, indices)
    averaged = normals[indices].sum(axis=1)
    agree = np.einsum("ij,ij->i", geometric, averaged) > 0.0
    assert agree.mean() > 0.95
    # the only disagreeing triangles are the zero-area ones on collapsed patch edges
    area = np.linalg.norm(geometric, axis=1)
    assert np.all(agree | (area < 1e-12))


def test_teapot_faces_outward(teapot: tuple[FloatArray, FloatArray, IntArray]) -> None:
    positions, normals, indices = teapot
    tri = positions[indices]
    signed_volume = (
        np.einsum("ij,ij->", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) / 6.0
    )
    assert signed_volume > 0.5  # a nearly closed surface, wound outward
    # body (patches 4-11, 81 vertices each): normals point away from the vertical axis,
    # which passes through the bottom centre
    axis = positions[np.argmin(positions[:, 1]), [0, 2]]
    body = slice(4 * 81, 12 * 81)
    radial = positions[body][:, [0, 2]] - axis
    assert np.all(np.einsum("ij,ij->i", normals[body][:, [0, 2]], radial) > 0.0)


def test_outward_signs_detect_flipped_patches(patches: FloatArray) -> None:
    signs = outward_patch_signs(patches)
    flipped = patches.copy()
    which = [0, 5, 13, 17, 21, 30]
    flipped[which] = flipped[which][:, ::-1]  # reverse u: the opposite orientation
    expected = signs.copy()
    expected[which] *= -1
    np.testing.assert_array_equal(outward_patch_signs(flipped), expected)
    # and tessellate() undoes the damage: the same triangles' geometric normals
    p0, _, i0 = tessellate(patches, 4)
    p1, _, i1 = tessellate(flipped, 4)
    n0 = face_normals(p0, i0)
    n1 = face_normals(p1, i1)
    area0 = np.linalg.norm(n0, axis=1) > 1e-12
    np.testing.assert_allclose(n0.sum(axis=0), n1.sum(axis=0), atol=1e-9)
    assert area0.sum() == (np.linalg.norm(n1, axis=1) > 1e-12).sum()


def test_committed_teapot_obj_matches_regeneration(
    teapot: tuple[FloatArray, FloatArray, IntArray], tmp_path: Path
) -> None:
    positions, normals, indices = teapot
    committed = parse_obj(OBJ_PATH)
    np.testing.assert_allclose(committed[0], positions, atol=1e-6)
    np.testing.assert_allclose(committed[1], normals, atol=1e-6)
    np.testing.assert_array_equal(committed[2], indices)
    assert (
        "python scripts/gen_teapot.py"
        in OBJ_PATH.read_text(encoding="utf-8").splitlines()[1]
    )
    # write_obj round-trips through its own format
    out = tmp_path / "teapot.obj"
    write_obj(out, positions, normals, indices)
    again = parse_obj(out)
    np.testing.assert_allclose(again[0], positions, atol=1e-6)
    np.testing.assert_array_equal(again[2], indices)


def test_committed_teapot_obj_loads_with_trimesh() -> None:
    mesh = trimesh.load(OBJ_PATH, process=False)
    assert isinstance(mesh, trimesh.Trimesh)
    positions, normals, indices = parse_obj(OBJ_PATH)
    assert len(mesh.faces) == 4096
    np.testing.assert_allclose(mesh.vertices, positions, atol=1e-9)
    np.testing.assert_array_equal(mesh.faces, indices)
    np.testing.assert_allclose(mesh.vertex_normals, normals, atol=1e-6)


def test_gem_is_closed_and_outward() -> None:
    mesh = trimesh.load(GEM_PATH, process=False)
    assert isinstance(mesh, trimesh.Trimesh)
    assert 20 <= len(mesh.faces) <= 300
    assert mesh.is_watertight
    assert mesh.is_winding_consistent
    assert mesh.volume > 0.0
    assert mesh.is_convex
    assert np.all(np.abs(mesh.bounds) <= 1.0 + 1e-9)
    assert "vn " not in GEM_PATH.read_text(encoding="utf-8")


def test_committed_gem_matches_regeneration() -> None:
    positions, indices = gem()
    committed, normals, faces = parse_obj(GEM_PATH)
    assert normals.shape == (0, 3)
    np.testing.assert_allclose(committed, positions, atol=1e-6)
    np.testing.assert_array_equal(faces, indices)
    assert len(indices) == 80


def test_generators_write_into_the_shipped_assets() -> None:
    """One folder: where the scripts write is where the package's asset library reads."""
    assert OBJ_PATH.parent == GEM_PATH.parent == BPT_PATH.parent == SHIPPED_DIR
    assert OBJ_PATH.is_file() and GEM_PATH.is_file()

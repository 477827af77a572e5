"""Hostile mesh files (tests/hostile/mesh_files.py) refused in bounded time and memory; legitimate ones load as
trimesh reads them; uploads stored compressed within a quota; damaged stores and bad names are AssetErrors.

Bounds, on the slow 2-core test machine: each hostile file is answered within `SECONDS` and with a tracemalloc
peak (numpy's allocations are traced) under `PEAK_BYTES`, at the service's default limit of 500,000 triangles.
"""

from __future__ import annotations

import errno
import inspect
import io
import os
import time
import tracemalloc
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import trimesh

from hostile import mesh_files
from lightlab.meshes import AssetError, AssetLibrary, Mesh, load_mesh_file
from lightlab.meshes.assets import SHIPPED_DIR, MeshTooLargeError, UploadQuotaError, content_id
from lightlab.meshes.files import obj_counts

SECONDS = 2.0
PEAK_BYTES = 64 * 1024 * 1024
LIMIT = mesh_files.LIMIT

# file name -> (error class, words its message holds)
EXPECTED: dict[str, tuple[type[AssetError], tuple[str, ...]]] = {
    "instancing-bomb.glb": (MeshTooLargeError, ("places its 1280-triangle mesh in 2000 nodes",
                                                "2,560,000 triangles", "the limit is 500,000")),
    "nested-instancing-bomb.glb": (MeshTooLargeError, ("320-triangle mesh in 2000 nodes", "640,000 triangles")),
    "vertex-bomb.glb": (MeshTooLargeError, ("400,000-vertex mesh in 4 nodes", "1,600,000 vertices", "1,500,000")),
    "lying-chunk.glb": (AssetError, ("chunk 0 says it is 1,000,000,000 bytes", "584 bytes follow")),
    "lying-bin-chunk.glb": (AssetError, ("chunk 1 says it is 2,147,483,648 bytes", "96 bytes follow")),
    "lying-length.glb": (AssetError, ("header says it is 4,294,967,295 bytes", "it is 604 bytes")),
    "accessor-overflow.glb": (AssetError, ("accessor 1 declares 100,000,000 VEC3", "buffer view 1 holds 48 bytes")),
    "view-overflow.glb": (AssetError, ("buffer view 1 covers bytes 48 to 2,147,483,696", "which holds 96")),
    "lying-buffer.glb": (AssetError, ("buffer 0 declares 1,000,000,000 bytes", "BIN chunk holds 96")),
    "repeated-views.glb": (AssetError, ("buffer views add up to 4,195,384,596 bytes",)),
    "bufferless-accessor.glb": (AssetError, ("accessor 2 has no buffer view",)),
    "node-cycle.glb": (AssetError, ("reached twice", "tree")),
    "node-dag.glb": (AssetError, ("node 19 is reached twice", "tree")),
    "huge-json.glb": (MeshTooLargeError, ("JSON chunk is 3,000,492 bytes", "2,097,152")),
    "archive.glb": (AssetError, ("does not start with `glTF`", "zip archive")),
    "scene.glb": (AssetError, ("does not start with `glTF`", ".gltf")),
    "lying-count.stl": (AssetError, ("declares 1,000,000,000 triangles", "is 134 bytes", "room for 1 triangle")),
    "short.stl": (AssetError, ("10 bytes", "84 bytes")),
    "huge-count-ascii.ply": (AssetError, ("1,099,511,627,776 `vertex` elements", "at most 4 lines")),
    "huge-count-binary.ply": (AssetError, ("1,099,511,627,776 `vertex` elements", "64 bytes after its header")),
    "truncated.ply": (AssetError, ("162 `vertex` elements, 320 `face` elements (6104 bytes)", "3052 bytes",
                                   "truncated")),
    "bad-index.ply": (AssetError, ("outside 0..2",)),
    "many-faces.ply": (MeshTooLargeError, ("declares 600,000 faces", "the limit is 500,000 triangles")),
    "lying.off": (AssetError, ("999,999,999 vertices and 999,999,999 faces", "at most 3 lines")),
    "bad-index.off": (AssetError, ("face index outside",)),
    "repeated-faces.obj": (MeshTooLargeError, ("1,966,080 triangles", "the limit is 500,000")),
    "one-polygon.obj": (MeshTooLargeError, ("1,000,000 triangles",)),
    "vertex-lines.obj": (MeshTooLargeError, ("1,600,000 vertices", "1,500,000")),
    "out-of-range.obj": (AssetError, ("vertex index is outside its vertices",)),
    "negative-index.obj": (AssetError, ("vertex index is outside its vertices",)),
    "nan.obj": (AssetError, ("NaN or infinite",)),
    "infinite.obj": (AssetError, ("NaN or infinite",)),
    "words.obj": (AssetError, ("holds no triangles",)),
    "noise.obj": (AssetError, ("OBJ",)),
    **{f"empty.{kind}": (AssetError, (f"the {kind.upper()} file is empty",)) for kind in ("obj", "stl", "ply", "off",
                                                                                          "glb")},
    **{f"blank.{kind}": (AssetError, (f"the {kind.upper()} file is empty",)) for kind in ("obj", "off")},
}


def generated() -> list[tuple[str, bytes, str]]:
    """Every file of the zero-argument generators, as the HTTP corpus collects them."""
    found = []
    for name, function in inspect.getmembers(mesh_files, inspect.isfunction):
        if name.startswith("_") or function.__module__ != mesh_files.__name__:
            continue
        if any(p.default is inspect.Parameter.empty for p in inspect.signature(function).parameters.values()):
            continue
        produced = function()
        found.extend(produced if isinstance(produced, list) else [produced])
    return found


FILES = {filename: (data, what) for filename, data, what in generated()}


def measured(call: Callable[[], Any]) -> tuple[Any, float, int]:
    """(what `call` returned or raised, seconds, tracemalloc peak bytes)."""
    tracemalloc.start()
    start = time.perf_counter()
    try:
        result: Any = call()
    except Exception as exc:
        result = exc
    seconds = time.perf_counter() - start
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return result, seconds, peak


def kind_of(filename: str) -> str:
    return filename.rsplit(".", 1)[1]


def test_every_generated_file_has_an_expectation() -> None:
    assert set(FILES) == set(EXPECTED) | mesh_files.ACCEPTED
    assert all(len(data) < 16 * 1024 * 1024 for data, _ in FILES.values())  # under the service's body limit


@pytest.mark.parametrize("filename", sorted(EXPECTED))
def test_hostile_file_is_refused_in_bounded_time_and_memory(filename: str) -> None:
    data, what = FILES[filename]
    error, words = EXPECTED[filename]
    result, seconds, peak = measured(lambda: load_mesh_file(data, kind_of(filename), LIMIT))
    assert isinstance(result, error), f"{filename} ({what}): {result!r}"
    message = str(result)
    for word in words:
        assert word in message, message
    assert seconds < SECONDS, f"{filename}: {seconds:.2f} s"
    assert peak < PEAK_BYTES, f"{filename}: {peak / 2**20:.1f} MiB"


def test_texture_bomb_loads_without_decoding_its_image(monkeypatch: pytest.MonkeyPatch) -> None:
    import PIL.Image

    def no_decoding(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("an image was opened")

    monkeypatch.setattr(PIL.Image, "open", no_decoding)
    data, _ = FILES["texture-bomb.glb"]
    mesh, seconds, peak = measured(lambda: load_mesh_file(data, "glb", LIMIT))
    assert isinstance(mesh, Mesh), mesh
    assert mesh.triangle_count == 4 and mesh.colors is None
    assert seconds < SECONDS and peak < 4 * 1024 * 1024  # the image decoded would be 12 MiB


@pytest.mark.parametrize(("generator", "kind"), [(mesh_files.binary_stl, "stl"), (mesh_files.ascii_stl, "stl")])
def test_stl_over_the_limit_is_refused_before_parsing(generator: Callable[[int], tuple[str, bytes, str]],
                                                      kind: str) -> None:
    _, data, _ = generator(100_001)
    result, seconds, peak = measured(lambda: load_mesh_file(data, kind, 100_000))
    assert isinstance(result, MeshTooLargeError), result
    assert "100,001 triangles; the limit is 100,000" in str(result)
    assert seconds < SECONDS and peak < PEAK_BYTES
    _, small, _ = generator(3)
    assert load_mesh_file(small, kind, 3).triangle_count == 3


def test_without_a_limit_a_lying_file_is_still_refused() -> None:
    for filename in ("lying-count.stl", "huge-count-binary.ply", "lying.off", "accessor-overflow.glb"):
        with pytest.raises(AssetError):
            load_mesh_file(FILES[filename][0], kind_of(filename))


@pytest.mark.parametrize(("text", "triangles", "vertices"), [
    (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 1, 3),
    (b"v 0 0 0\r\nv 1 0 0\r\nf 1/1/1 2/2/2 3/3/3 4/4/4\r\n", 2, 2),
    # `fo 1 2 3` is 4 references to trimesh (`o` is read as one): 2 triangles
    (b"f 1 2 3 4 5\nf 1 2\nfo 1 2 3\n# f 1 2 3\n  f 1 2 3\nf\t1\t2\t3", 3 + 0 + 2 + 0 + 0 + 1, 0),
    (b"v 1 2 3", 0, 1),
])
def test_obj_counts(text: bytes, triangles: int, vertices: int) -> None:
    assert obj_counts(text) == (triangles, vertices)


def test_obj_counts_across_chunks() -> None:
    """Lines cut by the 1 MiB chunks are counted once."""
    line = b"f 1 2 3 4\n"  # 2 triangles
    data = b"v 0 0 0\n" * 3 + line * 300_000 + b"f" + b" 1" * 700_000 + b"\n"
    assert obj_counts(data) == (600_000 + 699_998, 3)


# --------------------------------------------------------------------------- legitimate files


def trimesh_reference(data: bytes, kind: str) -> Mesh:
    """The file as plain trimesh reads it: what `load_mesh_file` gave before it checked anything."""
    loaded: Any = trimesh.load(io.BytesIO(data), file_type=kind, process=False)
    if isinstance(loaded, trimesh.Scene):
        loaded = loaded.to_geometry()
    colors = None
    if getattr(loaded.visual, "kind", None) == "vertex":
        colors = np.asarray(loaded.visual.vertex_colors, dtype=np.float64) / 255.0
    return Mesh(np.asarray(loaded.vertices, dtype=np.float64), np.asarray(loaded.vertex_normals, dtype=np.float64),
                np.asarray(loaded.faces, dtype=np.int64), colors)


def assert_same(mesh: Mesh, reference: Mesh) -> None:
    np.testing.assert_array_equal(mesh.positions, reference.positions)
    np.testing.assert_array_equal(mesh.normals, reference.normals)
    np.testing.assert_array_equal(mesh.indices, reference.indices)
    assert (mesh.colors is None) == (reference.colors is None)
    if mesh.colors is not None and reference.colors is not None:
        np.testing.assert_array_equal(mesh.colors, reference.colors)


def two_instanced_meshes_glb() -> bytes:
    """Two meshes: a tetrahedron with vertex colors placed by two nodes (one nested under a rotated, scaled
    parent that places the second mesh, an icosphere with normals), as an exporter that instances writes it."""
    positions, indices = mesh_files._tetrahedron()
    ball = trimesh.creation.icosphere(subdivisions=1)
    blobs = [indices.astype("<u4").tobytes(), positions.astype("<f4").tobytes(),
             np.array([[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [255, 255, 255, 51]], "u1").tobytes(),
             np.asarray(ball.faces, "<u2").tobytes(), np.asarray(ball.vertices, "<f4").tobytes(),
             np.asarray(ball.vertex_normals, "<f4").tobytes()]
    views, offset = [], 0
    for blob in blobs:
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob)})
        offset += len(blob) + (-len(blob) % 4)
    binary = b"".join(blob + b"\0" * (-len(blob) % 4) for blob in blobs)
    low, high = np.min(ball.vertices, axis=0).tolist(), np.max(ball.vertices, axis=0).tolist()
    header = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0},
                  {"mesh": 1, "children": [2], "rotation": [0, 0, 0.2474040, 0.9689124], "scale": [2, 2, 2]},
                  {"mesh": 0, "translation": [3, 0, 0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 1, "COLOR_0": 2}, "indices": 0}]},
                   {"primitives": [{"attributes": {"POSITION": 4, "NORMAL": 5}, "indices": 3, "mode": 4}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5125, "count": 12, "type": "SCALAR"},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]},
            {"bufferView": 2, "componentType": 5121, "normalized": True, "count": 4, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5123, "count": 240, "type": "SCALAR"},
            {"bufferView": 4, "componentType": 5126, "count": 42, "type": "VEC3", "min": low, "max": high},
            {"bufferView": 5, "componentType": 5126, "count": 42, "type": "VEC3"},
        ],
        "bufferViews": views, "buffers": [{"byteLength": len(binary)}],
    }
    return mesh_files._glb(header, binary)


def exported(mesh: trimesh.Trimesh, kind: str, **options: Any) -> bytes:
    data: Any = mesh.export(file_type=kind, **options)
    return data.encode() if isinstance(data, str) else bytes(data)


def legitimate_files() -> dict[str, bytes]:
    positions, indices = mesh_files._tetrahedron()
    tetra = trimesh.Trimesh(positions, indices, process=False)
    files = {f"tetra.{kind}": exported(tetra, kind) for kind in ("obj", "stl", "ply", "off", "glb")}
    files["tetra-ascii.stl"] = exported(tetra, "stl_ascii")
    files["tetra-ascii.ply"] = exported(tetra, "ply", encoding="ascii")
    files["two-instanced.glb"] = two_instanced_meshes_glb()
    files["ball.obj"] = exported(trimesh.creation.icosphere(subdivisions=4), "obj")
    files["teapot.obj"] = (SHIPPED_DIR / "teapot.obj").read_bytes()
    files["gem.obj"] = (SHIPPED_DIR / "gem.obj").read_bytes()
    return files


LEGITIMATE = legitimate_files()


@pytest.mark.parametrize("filename", sorted(LEGITIMATE))
def test_legitimate_file_loads_as_trimesh_reads_it(filename: str) -> None:
    data = LEGITIMATE[filename]
    kind = kind_of(filename)
    assert_same(load_mesh_file(data, kind, LIMIT), trimesh_reference(data, kind))
    assert_same(load_mesh_file(data, kind), trimesh_reference(data, kind))


def test_the_instanced_glb_places_every_instance_with_colors() -> None:
    mesh = load_mesh_file(LEGITIMATE["two-instanced.glb"], "glb", LIMIT)
    assert mesh.triangle_count == 4 + 4 + 80
    # the instances of the colored mesh keep their colors (the ball, without any, gets trimesh's gray)
    assert mesh.colors is not None and mesh.colors.shape == (mesh.vertex_count, 4)
    np.testing.assert_allclose(mesh.colors[-4:], np.array([[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1], [1, 1, 1, 0.2]]))
    with pytest.raises(MeshTooLargeError, match=r"places 2 meshes in 3 nodes \(the most: mesh 1, 80 triangles in "
                                                r"1 node\): 88 triangles; the limit is 87"):
        load_mesh_file(LEGITIMATE["two-instanced.glb"], "glb", 87)


def test_a_glb_material_keeps_todays_colors() -> None:
    """A primitive with a material and COLOR_0: trimesh kept the colors aside before, and the mesh has none."""
    positions, indices = mesh_files._tetrahedron()
    data = mesh_files._glb_mesh(positions, indices, [{"mesh": 0}], colors=np.full((4, 4), 200),
                                extra={"materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]}}]})
    header, binary = mesh_files._split_glb(data)
    header["meshes"][0]["primitives"][0]["material"] = 0
    data = mesh_files._glb(header, binary)
    assert_same(load_mesh_file(data, "glb"), trimesh_reference(data, "glb"))


# --------------------------------------------------------------------------- storage


def tetra_ply(tag: int = 0) -> bytes:
    positions, indices = mesh_files._tetrahedron()
    return exported(trimesh.Trimesh(positions + tag, indices, process=False), "ply")


def test_stored_compressed_float32_where_exact_and_loaded_back_identical(tmp_path: Path) -> None:
    colors = np.array([[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [255, 255, 255, 51]], dtype=np.uint8)
    positions, indices = mesh_files._tetrahedron()
    data = exported(trimesh.Trimesh(positions, indices, vertex_colors=colors, process=False), "ply")
    library = AssetLibrary(upload_dir=tmp_path)
    ident, mesh = library.store_upload(data, "ply")
    stored = tmp_path / f"{ident}.npz"
    with zipfile.ZipFile(stored) as archive:
        assert {info.compress_type for info in archive.infolist()} == {zipfile.ZIP_DEFLATED}
    with np.load(stored) as z:
        assert z["positions"].dtype == np.float32  # the file's float32 corners are exact in float32
        assert z["indices"].dtype == np.int32
        # the normals and colors are float64 that float32 would round: kept as float64
        assert z["normals"].dtype == (np.float32 if np.array_equal(mesh.normals.astype(np.float32), mesh.normals)
                                      else np.float64)
        assert z["colors"].dtype == np.float64
    again = AssetLibrary(upload_dir=tmp_path).resolve(ident)
    assert again.positions.dtype == again.normals.dtype == np.float64 and again.indices.dtype == np.int64
    assert_same(again, mesh)
    assert library.upload_bytes() == stored.stat().st_size


def test_an_old_uncompressed_float64_store_still_loads(tmp_path: Path) -> None:
    mesh = load_mesh_file(tetra_ply(), "ply")
    ident = content_id(tetra_ply())
    np.savez(tmp_path / f"{ident}.npz", positions=mesh.positions, normals=mesh.normals, indices=mesh.indices)
    assert_same(AssetLibrary(upload_dir=tmp_path).resolve(ident), mesh)


def age(path: Path, seconds_ago: float) -> None:
    when = time.time() - seconds_ago
    os.utime(path, (when, when))


def test_the_quota_evicts_the_oldest_unreferenced_uploads(tmp_path: Path) -> None:
    library = AssetLibrary(upload_dir=tmp_path)
    ids = [library.store_upload(tetra_ply(k), "ply")[0] for k in range(4)]
    size = max((tmp_path / f"{i}.npz").stat().st_size for i in ids)
    for k, ident in enumerate(ids):
        age(tmp_path / f"{ident}.npz", 1000 - k)  # ids[0] oldest
    quota = library.upload_bytes() + size  # room for one more, then none
    new = [library.store_upload(tetra_ply(10 + k), "ply", quota_bytes=quota, referenced={ids[0]})[0]
           for k in range(3)]
    left = {p.name[:-4] for p in tmp_path.glob("*.npz")}
    # the first new one fitted; the next two evicted ids[1] then ids[2] (ids[0] is referenced)
    assert left == {ids[0], ids[3], *new}
    assert library.upload_bytes() <= quota
    with pytest.raises(AssetError, match="unknown asset"):
        AssetLibrary(upload_dir=tmp_path).resolve(ids[1])


def test_a_re_upload_renews_its_time_so_it_is_evicted_last(tmp_path: Path) -> None:
    library = AssetLibrary(upload_dir=tmp_path)
    old, newer = (library.store_upload(tetra_ply(k), "ply")[0] for k in range(2))
    age(tmp_path / f"{old}.npz", 1000)
    age(tmp_path / f"{newer}.npz", 500)
    library.store_upload(tetra_ply(0), "ply")  # the old one again
    library.store_upload(tetra_ply(2), "ply", quota_bytes=library.upload_bytes())
    assert (tmp_path / f"{old}.npz").exists() and not (tmp_path / f"{newer}.npz").exists()


def test_a_quota_full_of_referenced_uploads_refuses(tmp_path: Path) -> None:
    library = AssetLibrary(upload_dir=tmp_path)
    kept = library.store_upload(tetra_ply(0), "ply")[0]
    before = sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(UploadQuotaError, match=r"quota of .* bytes is full"):
        library.store_upload(tetra_ply(1), "ply", quota_bytes=library.upload_bytes() + 300, referenced={kept})
    with pytest.raises(UploadQuotaError, match="more than the whole upload quota of 10 bytes"):
        library.store_upload(tetra_ply(1), "ply", quota_bytes=10)
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_too_little_free_disk_refuses(tmp_path: Path) -> None:
    library = AssetLibrary(upload_dir=tmp_path)
    with pytest.raises(UploadQuotaError, match="must stay free"):
        library.store_upload(tetra_ply(), "ply", min_free_bytes=2**62)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("where", "error", "raised"), [
    ("fsync", OSError(errno.ENOSPC, "No space left on device"), UploadQuotaError),
    ("replace", PermissionError(errno.EACCES, "Permission denied"), PermissionError),
])
def test_a_failed_write_leaves_no_temporary(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, where: str,
                                            error: OSError, raised: type[Exception]) -> None:
    def fail(*args: Any) -> None:
        raise error

    monkeypatch.setattr(os, where, fail)
    with pytest.raises(raised):
        AssetLibrary(upload_dir=tmp_path).store_upload(tetra_ply(), "ply")
    monkeypatch.undo()
    assert list(tmp_path.iterdir()) == []


def test_old_temporaries_are_swept_on_the_first_store(tmp_path: Path) -> None:
    stale, fresh = tmp_path / f".{'a' * 64}.x1.npz", tmp_path / f".{'b' * 64}.x2.npz"
    stale.write_bytes(b"half a mesh")
    fresh.write_bytes(b"another process writing")
    age(stale, 3600)
    AssetLibrary(upload_dir=tmp_path).store_upload(tetra_ply(), "ply")
    assert not stale.exists() and fresh.exists()


# --------------------------------------------------------------------------- names and damaged stores


@pytest.mark.parametrize("name", ["teapot\n", "teapot\x00", "../teapot", "/etc/passwd", "", "a" * 201, ".hidden",
                                  "tea pot", f"{'a' * 64}\n"])
def test_names_are_checked_whole_before_any_file_is_touched(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    def touched(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("the file system was looked at")

    library = AssetLibrary(upload_dir=Path("/nonexistent"))
    for method in ("is_file", "exists", "iterdir", "read_bytes"):
        monkeypatch.setattr(Path, method, touched)
    with pytest.raises(AssetError, match="an asset's name is a letter or digit"):
        library.resolve(name)


def test_shipped_names_still_resolve() -> None:
    library = AssetLibrary()
    assert library.resolve("teapot").triangle_count == 4096
    assert library.resolve("gem").triangle_count == 80


def damaged_stores(mesh: Mesh) -> dict[str, Callable[[Path], None]]:
    def arrays(**changes: Any) -> Callable[[Path], None]:
        def write(path: Path) -> None:
            base: dict[str, Any] = {"positions": mesh.positions, "normals": mesh.normals, "indices": mesh.indices}
            base.update(changes)
            with path.open("wb") as out:
                np.savez(out, **{k: v for k, v in base.items() if v is not None})
        return write

    def truncated(path: Path) -> None:
        arrays()(path)
        path.write_bytes(path.read_bytes()[:100])

    return {
        "truncated": truncated,
        "not a zip": lambda path: path.write_bytes(b"this is not a zip archive"),
        "a .npy, not an .npz": lambda path: np.save(path.open("wb"), mesh.positions),
        "an array missing": arrays(normals=None),
        "an array too many": arrays(extra=np.zeros(3)),
        "positions of the wrong shape": arrays(positions=mesh.positions[:, :2]),
        "normals of the wrong count": arrays(normals=mesh.normals[:2]),
        "indices of floats": arrays(indices=mesh.indices.astype(np.float64)),
        "indices out of range": arrays(indices=mesh.indices + 100),
        "negative indices": arrays(indices=-mesh.indices - 1),
        "NaN positions": arrays(positions=np.full_like(mesh.positions, np.nan)),
        "colors of the wrong shape": arrays(colors=np.zeros((1, 4))),
        "a pickled object": lambda path: np.savez(path.open("wb"), positions=np.array([{"a": 1}], dtype=object),
                                                  normals=mesh.normals, indices=mesh.indices),
    }


@pytest.mark.parametrize("damage", sorted(damaged_stores(load_mesh_file(tetra_ply(), "ply"))))
def test_a_damaged_store_is_an_asset_error_and_a_new_upload_replaces_it(tmp_path: Path, damage: str) -> None:
    data = tetra_ply()
    ident, mesh = AssetLibrary(upload_dir=tmp_path).store_upload(data, "ply")
    damaged_stores(mesh)[damage](tmp_path / f"{ident}.npz")
    with pytest.raises(AssetError, match=f"the stored mesh {ident} is damaged .*: upload its file again"):
        AssetLibrary(upload_dir=tmp_path).resolve(ident)
    AssetLibrary(upload_dir=tmp_path).store_upload(data, "ply")
    assert_same(AssetLibrary(upload_dir=tmp_path).resolve(ident), mesh)

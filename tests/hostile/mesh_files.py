"""Hostile mesh files, one generator each: plain functions answering `(file name, bytes, what it is)`.

Shared by the meshes tests (tests/test_mesh_files_hostile.py) and the HTTP corpus (tests/hostile/corpus.py
takes every public function here that needs no argument). Sized against the service's defaults:
`max_upload_triangles` 500,000 and `max_upload_bytes` 16 MiB; each file stays under 16 MiB, so that it is
the mesh check, not the body limit, that refuses it. Every zero-argument file is refused (400) at those
defaults except those named in `ACCEPTED`, which load without what makes them hostile. Functions that
take an argument (a count) are for tests that choose their own limit.
"""

from __future__ import annotations

import json
import struct
import zlib
from typing import Any

import numpy as np

MeshFile = tuple[str, bytes, str]

LIMIT = 500_000
"""The service's default `max_upload_triangles`, which the files below are sized against."""

ACCEPTED = frozenset({"texture-bomb.glb"})
"""Files the service stores (201): a 4-megapixel texture that must never be decoded."""


# --------------------------------------------------------------------------- building blocks


def _glb(header: dict[str, Any], binary: bytes = b"") -> bytes:
    """A GLB of `header` (the JSON chunk) and `binary` (the BIN chunk), both padded as the format says."""
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text
    if binary:
        body += struct.pack("<II", len(binary), 0x004E4942) + binary
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


def _glb_mesh(positions: np.ndarray[Any, Any], indices: np.ndarray[Any, Any], nodes: list[dict[str, Any]],
             colors: np.ndarray[Any, Any] | None = None, extra: dict[str, Any] | None = None) -> bytes:
    """A GLB of one mesh (float32 positions, uint32 indices, optional uint8 RGBA colors) placed by `nodes`."""
    blobs = [np.ascontiguousarray(indices, dtype="<u4").tobytes(),
             np.ascontiguousarray(positions, dtype="<f4").tobytes()]
    if colors is not None:
        blobs.append(np.ascontiguousarray(colors, dtype=np.uint8).tobytes())
    views, offset = [], 0
    for blob in blobs:
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob)})
        offset += len(blob) + (-len(blob) % 4)
    binary = b"".join(blob + b"\0" * (-len(blob) % 4) for blob in blobs)
    accessors: list[dict[str, Any]] = [
        {"bufferView": 0, "componentType": 5125, "count": int(np.size(indices)), "type": "SCALAR"},
        {"bufferView": 1, "componentType": 5126, "count": len(positions), "type": "VEC3",
         "min": np.min(positions, axis=0).tolist(), "max": np.max(positions, axis=0).tolist()},
    ]
    attributes = {"POSITION": 1}
    if colors is not None:
        accessors.append({"bufferView": 2, "componentType": 5121, "normalized": True, "count": len(colors),
                          "type": "VEC4"})
        attributes["COLOR_0"] = 2
    header: dict[str, Any] = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}], "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": attributes, "indices": 0, "mode": 4}]}],
        "accessors": accessors, "bufferViews": views, "buffers": [{"byteLength": len(binary)}],
    }
    header.update(extra or {})
    return _glb(header, binary)


def _icosphere(subdivisions: int) -> tuple[np.ndarray[Any, Any], np.ndarray[Any, Any]]:
    """(positions, indices) of an icosphere of 20 * 4**subdivisions triangles."""
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
    return np.asarray(sphere.vertices), np.asarray(sphere.faces)


def _tetrahedron() -> tuple[np.ndarray[Any, Any], np.ndarray[Any, Any]]:
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
    return positions, np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def _png(width: int, height: int) -> bytes:
    """A valid RGB PNG of one color: compresses to a few KB whatever its size."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    raw = (b"\0" + b"\x80" * (3 * width)) * height
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


_PLY_HEADER = ("ply\nformat {fmt} 1.0\nelement vertex {v}\nproperty float x\nproperty float y\nproperty float z\n"
               "element face {f}\nproperty list uchar int vertex_indices\nend_header\n")


# --------------------------------------------------------------------------- GLB


def instancing_bomb_glb() -> MeshFile:
    positions, indices = _icosphere(3)  # 1,280 triangles
    nodes = [{"mesh": 0, "translation": [float(i % 50), float(i // 50), 0.0]} for i in range(2000)]
    return ("instancing-bomb.glb", _glb_mesh(positions, indices, nodes),
            "a 1,280-triangle mesh placed by 2,000 nodes: 2,560,000 triangles once flattened")


def nested_instancing_bomb_glb() -> MeshFile:
    """Instances hidden in a deep tree: every node places the mesh and has one child."""
    positions, indices = _icosphere(2)  # 320 triangles
    nodes: list[dict[str, Any]] = [{"mesh": 0, "children": [i + 1], "translation": [0.0, 0.0, 0.01]}
                                   for i in range(1999)]
    nodes.append({"mesh": 0})
    data = _glb_mesh(positions, indices, nodes, extra={"scenes": [{"nodes": [0]}]})
    return "nested-instancing-bomb.glb", data, "a 320-triangle mesh placed by each of 2,000 nested nodes: 640,000"


def vertex_bomb_glb() -> MeshFile:
    """One triangle, but 400,000 unused vertices, placed 4 times: 1.6 million vertices flattened."""
    positions = np.zeros((400_000, 3))
    positions[1, 0] = positions[2, 1] = 1.0
    nodes = [{"mesh": 0, "translation": [float(i), 0.0, 0.0]} for i in range(4)]
    return ("vertex-bomb.glb", _glb_mesh(positions, np.array([[0, 1, 2]]), nodes),
            "one triangle with 400,000 vertices placed by 4 nodes: 1,600,000 vertices flattened")


def texture_bomb_glb() -> MeshFile:
    positions, indices = _tetrahedron()
    image = _png(2048, 2048)
    index_bytes = np.ascontiguousarray(indices, dtype="<u4").tobytes()
    position_bytes = positions.astype("<f4").tobytes()
    uv_bytes = np.zeros((4, 2), dtype="<f4").tobytes()
    binary = index_bytes + position_bytes + uv_bytes + image
    offsets = np.cumsum([0, len(index_bytes), len(position_bytes), len(uv_bytes)]).tolist()
    header = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 1, "TEXCOORD_0": 2}, "indices": 0, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0, "sampler": 0}], "samplers": [{}],
        "images": [{"bufferView": 3, "mimeType": "image/png"}],
        "accessors": [
            {"bufferView": 0, "componentType": 5125, "count": 12, "type": "SCALAR"},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
        ],
        "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n} for o, n in
                        zip(offsets, [len(index_bytes), len(position_bytes), len(uv_bytes), len(image)], strict=True)],
        "buffers": [{"byteLength": len(binary)}],
    }
    return ("texture-bomb.glb", _glb(header, binary),
            "a tetrahedron whose texture is a 2048x2048 PNG (4 megapixels, 12 MiB decoded) in a small file")


def lying_chunk_glb() -> MeshFile:
    positions, indices = _tetrahedron()
    data = bytearray(_glb_mesh(positions, indices, [{"mesh": 0}]))
    struct.pack_into("<I", data, 12, 1_000_000_000)  # the JSON chunk's length
    return "lying-chunk.glb", bytes(data), "a GLB whose JSON chunk says it is 1,000,000,000 bytes"


def lying_bin_chunk_glb() -> MeshFile:
    positions, indices = _tetrahedron()
    data = bytearray(_glb_mesh(positions, indices, [{"mesh": 0}]))
    json_length = struct.unpack_from("<I", data, 12)[0]
    struct.pack_into("<I", data, 20 + json_length, 2**31)  # the BIN chunk's length
    return "lying-bin-chunk.glb", bytes(data), "a GLB whose BIN chunk says it is 2 GiB"


def lying_length_glb() -> MeshFile:
    positions, indices = _tetrahedron()
    data = bytearray(_glb_mesh(positions, indices, [{"mesh": 0}]))
    struct.pack_into("<I", data, 8, 2**32 - 1)
    return "lying-length.glb", bytes(data), "a GLB whose header says the file is 4 GiB"


def accessor_overflow_glb() -> MeshFile:
    positions, indices = _tetrahedron()
    data = _glb_mesh(positions, indices, [{"mesh": 0}])
    header, binary = _split_glb(data)
    header["accessors"][1]["count"] = 100_000_000
    return "accessor-overflow.glb", _glb(header, binary), "a GLB accessor of 100,000,000 positions in a 48-byte view"


def view_overflow_glb() -> MeshFile:
    positions, indices = _tetrahedron()
    header, binary = _split_glb(_glb_mesh(positions, indices, [{"mesh": 0}]))
    header["bufferViews"][1]["byteLength"] = 2**31
    header["accessors"][1]["count"] = 2**31 // 12
    return "view-overflow.glb", _glb(header, binary), "a GLB buffer view of 2 GiB in a 112-byte buffer"


def lying_buffer_glb() -> MeshFile:
    positions, indices = _tetrahedron()
    header, binary = _split_glb(_glb_mesh(positions, indices, [{"mesh": 0}]))
    header["buffers"][0]["byteLength"] = 10**9
    return "lying-buffer.glb", _glb(header, binary), "a GLB whose buffer says it is 1,000,000,000 bytes"


def repeated_views_glb() -> MeshFile:
    """Views are copied one by one: 4,000 views of the same 1 MiB would be 4 GiB."""
    positions = np.zeros((87_382, 3))
    positions[1, 0] = positions[2, 1] = 1.0
    header, binary = _split_glb(_glb_mesh(positions, np.array([[0, 1, 2]]), [{"mesh": 0}]))
    header["bufferViews"].extend([dict(header["bufferViews"][1]) for _ in range(4000)])
    return "repeated-views.glb", _glb(header, binary), "a GLB with 4,000 buffer views of the same 1 MiB"


def bufferless_accessor_glb() -> MeshFile:
    positions, indices = _tetrahedron()
    header, binary = _split_glb(_glb_mesh(positions, indices, [{"mesh": 0}]))
    header["accessors"].append({"componentType": 5126, "count": 10**9, "type": "MAT4"})
    return ("bufferless-accessor.glb", _glb(header, binary),
            "a GLB accessor of 10^9 4x4 matrices with no buffer view (trimesh would allocate 64 GB of zeros)")


def node_cycle_glb() -> MeshFile:
    positions, indices = _tetrahedron()
    nodes = [{"mesh": 0, "children": [1]}, {"mesh": 0, "children": [0]}]
    return ("node-cycle.glb", _glb_mesh(positions, indices, nodes, extra={"scenes": [{"nodes": [0]}]}),
            "a GLB whose two nodes are each other's child")


def node_dag_glb() -> MeshFile:
    """A node shared by many parents: a tree walk that does not check would place it once per path."""
    positions, indices = _icosphere(3)
    nodes: list[dict[str, Any]] = [{"children": [1, 2]} for _ in range(20)]
    for i in range(19):
        nodes[i]["children"] = [i + 1, i + 1]
    nodes[19] = {"mesh": 0}
    return ("node-dag.glb", _glb_mesh(positions, indices, nodes, extra={"scenes": [{"nodes": [0]}]}),
            "a GLB whose 20 nodes each name the next twice: 2^19 paths to one 1,280-triangle mesh")


def huge_json_glb() -> MeshFile:
    positions, indices = _tetrahedron()
    header, binary = _split_glb(_glb_mesh(positions, indices, [{"mesh": 0}]))
    header["extras"] = [0] * 1_500_000
    return "huge-json.glb", _glb(header, binary), "a GLB whose JSON chunk is 3 MB of small numbers"


def zip_as_glb() -> MeshFile:
    import io
    import zipfile

    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("model.gltf", json.dumps({"asset": {"version": "2.0"}}))
        archive.writestr("big.bin", b"\0" * 10_000_000)
    return "archive.glb", buffer.getvalue(), "a zip archive named .glb (10 MB inside)"


def gltf_json_as_glb() -> MeshFile:
    return "scene.glb", json.dumps({"asset": {"version": "2.0"}}).encode(), "the JSON of a .gltf named .glb"


def _split_glb(data: bytes) -> tuple[dict[str, Any], bytes]:
    json_length = struct.unpack_from("<I", data, 12)[0]
    header = json.loads(data[20:20 + json_length])
    return header, data[28 + json_length:]


# --------------------------------------------------------------------------- STL


def lying_binary_stl() -> MeshFile:
    return ("lying-count.stl", b"\0" * 80 + struct.pack("<I", 10**9) + b"\0" * 50,
            "a binary STL that says it holds 1,000,000,000 triangles and holds one")


def short_stl() -> MeshFile:
    return "short.stl", b"\0" * 10, "10 bytes named .stl"


def binary_stl(triangles: int) -> MeshFile:
    """An honest binary STL of `triangles` (degenerate) triangles."""
    return (f"binary-{triangles}.stl", b"\0" * 80 + struct.pack("<I", triangles) + b"\0" * (50 * triangles),
            f"a binary STL of {triangles:,} triangles")


def ascii_stl(triangles: int) -> MeshFile:
    """An honest ASCII STL of `triangles` triangles, written as tersely as trimesh reads it."""
    facet = b"facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
    return (f"ascii-{triangles}.stl", b"solid bomb\n" + facet * triangles + b"endsolid bomb\n",
            f"an ASCII STL of {triangles:,} triangles")


# --------------------------------------------------------------------------- PLY


def huge_ascii_ply() -> MeshFile:
    return ("huge-count-ascii.ply", _PLY_HEADER.format(fmt="ascii", v=2**40, f=1).encode() + b"0 0 0\n" * 3,
            "an ASCII PLY that says it holds 2^40 vertices and holds 3")


def huge_binary_ply() -> MeshFile:
    return ("huge-count-binary.ply", _PLY_HEADER.format(fmt="binary_little_endian", v=2**40, f=1).encode()
            + b"\0" * 64, "a binary PLY that says it holds 2^40 vertices")


def truncated_binary_ply() -> MeshFile:
    positions, indices = _icosphere(2)
    faces = np.zeros(len(indices), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    faces["n"], faces["i"] = 3, indices
    body = positions.astype("<f4").tobytes() + faces.tobytes()
    data = _PLY_HEADER.format(fmt="binary_little_endian", v=len(positions), f=len(indices)).encode() + body
    return ("truncated.ply", data[:len(data) - len(body) // 2],
            "a binary icosphere PLY (162 vertices, 320 faces) cut off halfway through its data")


def bad_index_ply() -> MeshFile:
    return ("bad-index.ply", _PLY_HEADER.format(fmt="ascii", v=3, f=1).encode() + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
            "an ASCII PLY whose face names vertex 7 of 3")


def many_faces_ply() -> MeshFile:
    faces = 600_000
    records = np.zeros(faces, dtype=[("n", "u1"), ("i", "<i4", (3,))])
    records["n"], records["i"] = 3, [0, 1, 2]
    data = (_PLY_HEADER.format(fmt="binary_little_endian", v=3, f=faces).encode()
            + np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype="<f4").tobytes() + records.tobytes())
    return "many-faces.ply", data, "an honest binary PLY of 600,000 faces (7.8 MB), over the triangle limit"


# --------------------------------------------------------------------------- OFF


def lying_off() -> MeshFile:
    return "lying.off", b"OFF\n999999999 999999999 0\n0 0 0\n", "an OFF that says it holds a billion vertices and faces"


def bad_index_off() -> MeshFile:
    return "bad-index.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", "an OFF whose face names vertex 5 of 3"


# --------------------------------------------------------------------------- OBJ


def repeated_faces_obj() -> MeshFile:
    data = b"v 0 0 0\nv 1 0 0\nv 0 1 0\n" + b"f 1 2 3\n" * (15 * 1024 * 1024 // 8)
    return "repeated-faces.obj", data, "15 MiB of `f 1 2 3`: 1,966,080 triangles of 3 vertices"


def one_polygon_obj() -> MeshFile:
    """One face line of 1,000,000 references: 999,998 triangles in a fan."""
    return ("one-polygon.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf" + b" 1 2 3" * 333_334 + b"\n",
            "one face line of 1,000,002 vertex references (a 1,000,000-triangle fan)")


def vertex_lines_obj() -> MeshFile:
    return ("vertex-lines.obj", b"v 0 0 0\n" * 1_600_000 + b"f 1 2 3\n",
            "one triangle and 1,600,000 vertex lines (12.8 MB)")


def out_of_range_obj() -> MeshFile:
    return "out-of-range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n", "an OBJ face naming vertex 99 of 3"


def negative_index_obj() -> MeshFile:
    return ("negative-index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -99\n",
            "an OBJ face naming the vertex 99 before the last of 3")


def nan_obj() -> MeshFile:
    return "nan.obj", b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "an OBJ whose first vertex is NaN"


def infinite_obj() -> MeshFile:
    return "infinite.obj", b"v inf 0 0\nv 1 0 0\nv 0 1e999 0\nf 1 2 3\n", "an OBJ with infinite coordinates"


def words_obj() -> MeshFile:
    return "words.obj", b"hello world\n", "text that is not an OBJ"


def noise_obj() -> MeshFile:
    return "noise.obj", bytes(range(256)) * 64, "binary noise named .obj"


# --------------------------------------------------------------------------- every format


def empty_files() -> list[MeshFile]:
    return [(f"empty.{kind}", b"", f"an empty .{kind}") for kind in ("obj", "stl", "ply", "off", "glb")] + [
        (f"blank.{kind}", b" \n\t\n", f"a .{kind} of whitespace") for kind in ("obj", "off")]

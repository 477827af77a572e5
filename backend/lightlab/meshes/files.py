"""What a mesh file declares, checked against its real size and the triangle limit before trimesh reads it.

trimesh trusts a file's counts: a binary STL or PLY header sizes its arrays, a GLB's node tree is
flattened (every instance copied) before anyone can count its triangles, and a GLB's textures are
decoded. `check_mesh_file` reads only the headers (and, for OBJ and ASCII STL, counts with bytes
operations and numpy in bounded chunks), so that a file that lies about its sizes is an `AssetError`
saying which count and what the file really holds, and one over the limit a `MeshTooLargeError`,
both in time and memory proportional to the file at most. A GLB is handed on without its images,
textures and materials: nothing the renderers draw comes from them.

Vertices are bounded too (3 per triangle of the limit: no triangle needs more), so that a file of
one triangle and millions of unused vertices is no way around the limit.
"""

from __future__ import annotations

import base64
import binascii
import json
import re
import struct
from collections.abc import Sequence
from typing import Any

import numpy as np

_CHUNK = 1 << 20
MAX_GLB_JSON_BYTES = 2 * 1024 * 1024
"""A GLB's JSON chunk is parsed into Python objects (many times its size): the scene description of a
mesh within the limits is far smaller than this."""
_NOT_SPACE = re.compile(rb"\S")
_HEADER_BYTES = 64 * 1024
"""PLY and OFF headers are looked for in the first this many bytes."""


class AssetError(ValueError):
    """A mesh file that cannot be used; the message says why."""


class MeshTooLargeError(AssetError):
    """A mesh file over the triangle limit."""


def count_text(n: int) -> str:
    """A count as a person reads it: 5000, 12,800, 2,560,000."""
    return f"{n:,}" if abs(n) >= 10_000 else str(n)


def check_mesh_file(data: bytes, kind: str, max_triangles: int | None) -> bytes:
    """Check `data` (a file of `kind`, one of obj/stl/ply/off/glb) before trimesh parses it.

    Returns the bytes to hand trimesh: the file itself, or for GLB the file rebuilt without images,
    textures and materials. Raises `AssetError` for an empty file or one whose declared sizes its
    bytes cannot hold, `MeshTooLargeError` when what it declares is past `max_triangles` (or past 3
    vertices per allowed triangle).
    """
    what = kind.upper()
    if _NOT_SPACE.search(data) is None:
        raise AssetError(f"the {what} file is empty (no bytes, or only whitespace)")
    if kind == "stl":
        _check_stl(data, max_triangles)
    elif kind == "ply":
        _check_ply(data, max_triangles)
    elif kind == "off":
        _check_off(data, max_triangles)
    elif kind == "obj":
        _check_obj(data, max_triangles)
    elif kind == "glb":
        return _check_glb(data, max_triangles)
    return data


def _limit(what: str, triangles: int, vertices: int, max_triangles: int | None, how: str = "has",
           faces: bool = False) -> None:
    """`faces`: `triangles` counts polygons, each at least one triangle."""
    if max_triangles is None:
        return
    if triangles > max_triangles:
        noun, unit = ("faces", " triangles") if faces else ("triangles", "")
        raise MeshTooLargeError(f"the {what} file {how} {count_text(triangles)} {noun}; "
                                f"the limit is {count_text(max_triangles)}{unit}")
    if vertices > 3 * max_triangles:
        raise MeshTooLargeError(f"the {what} file {how} {count_text(vertices)} vertices; the limit is "
                                f"{count_text(3 * max_triangles)} (3 per triangle of the "
                                f"{count_text(max_triangles)}-triangle limit)")


def _line_breaks(data: bytes, start: int = 0) -> int:
    """An upper bound on the lines `str.splitlines` finds in `data[start:]` (every break it knows counted)."""
    breaks = (b"\n", b"\r", b"\x0b", b"\x0c", b"\x1c", b"\x1d", b"\x1e", b"\xc2\x85", b"\xe2\x80\xa8", b"\xe2\x80\xa9")
    return sum(data.count(c, start) for c in breaks) + 1


# --------------------------------------------------------------------------- STL

_STL_RECORD = 50


def _check_stl(data: bytes, max_triangles: int | None) -> None:
    if len(data) >= 84:
        declared = struct.unpack_from("<I", data, 80)[0]
        if 84 + _STL_RECORD * declared == len(data):  # trimesh's test for binary
            _limit("binary STL", declared, 3 * declared, max_triangles)
            return
    if data[:1024].lstrip()[:5].lower() == b"solid" and _count_ci(data, b"endsolid"):
        # trimesh reads 3 numbers after each `vertex`, case-insensitively
        vertices = _count_ci(data, b"vertex")
        _limit("ASCII STL", vertices // 3, vertices, max_triangles)
        return
    if len(data) < 84:
        raise AssetError(f"the STL file is {len(data)} bytes: neither ASCII (`solid` ... `endsolid`) nor a "
                         "binary STL (at least 84 bytes: an 80-byte header and a triangle count)")
    declared = struct.unpack_from("<I", data, 80)[0]
    room = (len(data) - 84) // _STL_RECORD
    raise AssetError(f"the binary STL file declares {count_text(declared)} triangles "
                     f"({count_text(84 + _STL_RECORD * declared)} bytes) but is {count_text(len(data))} bytes "
                     f"(room for {count_text(room)} triangle{'' if room == 1 else 's'}), and it is not an ASCII STL "
                     "either")


def _count_ci(data: bytes, word: bytes) -> int:
    """Occurrences of the lower-case `word` in `data`, any case, lower-cased a chunk at a time."""
    total, overlap = 0, len(word) - 1
    for start in range(0, len(data), _CHUNK):
        # the matches that start in this chunk: read `overlap` bytes past its end
        total += data[start:start + _CHUNK + overlap].lower().count(word)
    return total


# --------------------------------------------------------------------------- PLY

_PLY_TYPES = {
    "char": 1, "int8": 1, "uchar": 1, "uint8": 1, "short": 2, "int16": 2, "ushort": 2, "uint16": 2,
    "int": 4, "int32": 4, "uint": 4, "uint32": 4, "float": 4, "float32": 4, "double": 8, "float64": 8,
}
_PLY_DTYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2", "ushort": "u2",
    "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4",
    "double": "f8", "float64": "f8",
}


def _check_ply(data: bytes, max_triangles: int | None) -> None:
    end = data.find(b"end_header", 0, _HEADER_BYTES)
    if not data[:3].lower().startswith(b"ply") or end < 0:
        raise AssetError("the PLY file has no header (`ply` ... `end_header` in its first "
                         f"{count_text(_HEADER_BYTES)} bytes)")
    body = data.find(b"\n", end)
    body = len(data) if body < 0 else body + 1
    lines = data[:end].decode("latin-1").splitlines()
    encoding = lines[1].strip().lower() if len(lines) > 1 else ""
    # (name, count, [(property, count type or None, item type)])
    elements: list[tuple[str, int, list[tuple[str, str | None, str]]]] = []
    for number, raw in enumerate(lines[2:], start=3):
        words = raw.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        if words[0] == "element":
            if len(words) != 3 or not words[2].isdigit():
                raise AssetError(f"the PLY file's header line {number} ({raw.strip()!r}) is not "
                                 "`element <name> <count>`")
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property" and elements:
            if len(words) == 3 and words[1] in _PLY_TYPES:
                elements[-1][2].append((words[2], None, words[1]))
            elif len(words) == 5 and words[1] == "list" and words[2] in _PLY_TYPES and words[3] in _PLY_TYPES:
                elements[-1][2].append((words[4], words[2], words[3]))
            else:
                raise AssetError(f"the PLY file's header line {number} ({raw.strip()!r}) is not a property "
                                 f"of a known type ({', '.join(sorted(_PLY_TYPES))})")
    counts = {name: count for name, count, _ in elements}
    declared = sum(count for _, count, _ in elements)
    if "ascii" in encoding:
        # trimesh reads one element a line
        available = _line_breaks(data, body)
        if declared > available:
            raise AssetError(f"the ASCII PLY file declares {_element_list(elements)} "
                             f"({count_text(declared)} lines) but has at most {count_text(available)} lines "
                             "after its header")
    else:
        need = _ply_binary_bytes(data, body, elements, "big" in encoding)
        have = len(data) - body
        if need > have:
            raise AssetError(f"the binary PLY file declares {_element_list(elements)} ({count_text(need)} bytes) "
                             f"but has {count_text(have)} bytes after its header: it is truncated or lies")
    # each face is at least one triangle: the face count is a lower bound on the triangles
    _limit("PLY", counts.get("face", 0), counts.get("vertex", 0), max_triangles, how="declares", faces=True)


def _element_list(elements: Sequence[tuple[str, int, Any]]) -> str:
    return ", ".join(f"{count_text(count)} `{name}` element" + ("" if count == 1 else "s")
                     for name, count, _ in elements)


def _ply_binary_bytes(data: bytes, body: int, elements: Sequence[tuple[str, int, list[tuple[str, str | None, str]]]],
                      big: bool) -> int:
    """The bytes the elements take as trimesh reads them: each list as long as its first row's."""
    position = body
    for _, count, props in elements:
        row, list_seen = 0, False
        for _, count_type, item_type in props:
            if count_type is None:
                row += _PLY_TYPES[item_type]
                continue
            length = 0
            if not list_seen and count > 0 and position + row + _PLY_TYPES[count_type] <= len(data):
                code = (">" if big else "<") + _PLY_DTYPES[count_type]
                length = max(int(np.frombuffer(data, dtype=code, count=1, offset=position + row)[0]), 0)
            list_seen = True
            row += _PLY_TYPES[count_type] + length * _PLY_TYPES[item_type]
        position += count * row
    return position - body


# --------------------------------------------------------------------------- OFF

_OFF_HEADER = re.compile(rb"(COFF|OFF)")


def _check_off(data: bytes, max_triangles: int | None) -> None:
    head = data[:_HEADER_BYTES]
    found = _OFF_HEADER.search(head)
    if found is None:
        raise AssetError("the OFF file has no `OFF` header")
    rest = head[found.end():]
    counts: list[bytes] = []
    for raw in rest.splitlines():
        words = raw.split(b"#", 1)[0].split()
        if words:
            counts = words
            break
    try:
        vertices, faces = int(counts[0]), int(counts[1])
    except (IndexError, ValueError):
        raise AssetError("the OFF file has no `<vertices> <faces> <edges>` line after its `OFF` header") from None
    if vertices < 0 or faces < 0:
        raise AssetError(f"the OFF file declares {vertices} vertices and {faces} faces: counts cannot be negative")
    available = _line_breaks(data, found.end())
    if vertices + faces + 1 > available:
        raise AssetError(f"the OFF file declares {count_text(vertices)} vertices and {count_text(faces)} faces "
                         f"({count_text(vertices + faces)} lines) but has at most {count_text(available - 1)} "
                         "lines after its counts")
    _limit("OFF", faces, vertices, max_triangles, how="declares", faces=True)


# --------------------------------------------------------------------------- OBJ


def obj_counts(data: bytes) -> tuple[int, int]:
    """(triangles, vertices) an OBJ file's `f` and `v` lines make at most, counted in bounded chunks.

    As trimesh reads them: a face line is a line that starts with `f`, each whitespace-separated word
    after the `f` one vertex reference, a polygon of k references k - 2 triangles.
    """
    triangles, carry_refs, carry_is_face = 0, 0, False
    prev_newline, prev_space = True, True
    for start in range(0, len(data), _CHUNK):
        a = np.frombuffer(data, dtype=np.uint8, count=min(_CHUNK, len(data) - start), offset=start)
        newline = a == 10
        line_start = np.empty(len(a), dtype=bool)
        line_start[0] = prev_newline
        line_start[1:] = newline[:-1]
        face_start = line_start & (a == ord("f"))
        space = (a <= 32) | face_start  # the `f` itself is no reference
        word = ~space
        word[0] &= prev_space
        word[1:] &= space[:-1]
        line = np.cumsum(line_start, dtype=np.int32)  # 0: the line the previous chunk left unfinished
        n_lines = int(line[-1]) + 1
        is_face = np.zeros(n_lines, dtype=bool)
        is_face[0] = carry_is_face
        is_face[line[face_start]] = True
        refs = np.bincount(line[word], minlength=n_lines)
        refs[0] += carry_refs
        finished = refs[:-1][is_face[:-1]]
        triangles += int(np.maximum(finished - 2, 0).sum())
        carry_refs, carry_is_face = int(refs[-1]), bool(is_face[-1])
        prev_newline, prev_space = bool(newline[-1]), bool(space[-1])
    if carry_is_face:
        triangles += max(carry_refs - 2, 0)
    vertices = data.count(b"\nv ") + data.count(b"\nv\t") + int(data[:2] in (b"v ", b"v\t"))
    return triangles, vertices


def _check_obj(data: bytes, max_triangles: int | None) -> None:
    if max_triangles is None:
        return
    triangles, vertices = obj_counts(data)
    _limit("OBJ", triangles, vertices, max_triangles)


# --------------------------------------------------------------------------- GLB

_GLB_MAGIC = b"glTF"
_JSON_CHUNK = 0x4E4F534A
_BIN_CHUNK = 0x004E4942
_COMPONENT_BYTES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
_COMPONENT_NAMES = {5120: "byte", 5121: "unsigned byte", 5122: "short", 5123: "unsigned short",
                    5125: "unsigned int", 5126: "float"}
_TYPE_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_TRIANGLES, _STRIP = 4, 5
_MATERIAL_KEYS = ("images", "textures", "samplers", "materials")
_UNSUPPORTED_EXTENSIONS = ("KHR_draco_mesh_compression", "EXT_meshopt_compression")


def _magic_guess(data: bytes) -> str:
    if data[:4] == b"PK\x03\x04":
        return " (it is a zip archive)"
    if data.lstrip()[:1] == b"{":
        return " (it looks like the JSON of a .gltf, which is not supported: export a .glb)"
    return ""


def _int(value: Any, where: str, low: int = 0) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise AssetError(f"the GLB file's {where} is {json.dumps(value)[:40]}, not an integer of at least {low}")
    return value


def _list(value: Any, where: str) -> list[Any]:
    if not isinstance(value, list):
        raise AssetError(f"the GLB file's {where} is not a list")
    return value


def _dict(value: Any, where: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise AssetError(f"the GLB file's {where} is not an object")
    return value


def _item(items: list[Any], index: Any, where: str, what: str) -> dict[str, Any]:
    k = _int(index, where)
    if k >= len(items):
        raise AssetError(f"the GLB file's {where} is {k}, but it has {len(items)} {what}")
    return _dict(items[k], f"{what} {k}")


def _read_glb(data: bytes) -> tuple[dict[str, Any], bytes | None]:
    """The JSON chunk (parsed) and the BIN chunk of a GLB, every length checked against the file."""
    if data[:4] != _GLB_MAGIC:
        raise AssetError(f"the GLB file does not start with `glTF`{_magic_guess(data)}")
    if len(data) < 20:
        raise AssetError(f"the GLB file is {len(data)} bytes, shorter than its 12-byte header and a chunk header")
    version, length = struct.unpack_from("<II", data, 4)
    if version != 2:
        raise AssetError(f"the GLB file is glTF version {version}; only version 2 is supported")
    if length != len(data):
        raise AssetError(f"the GLB file's header says it is {count_text(length)} bytes but it is "
                         f"{count_text(len(data))} bytes")
    chunks: list[tuple[int, int, int]] = []  # (type, start, length)
    position = 12
    while position < len(data):
        if position + 8 > len(data):
            raise AssetError(f"the GLB file ends inside the header of its chunk {len(chunks)} "
                             f"(at byte {count_text(position)})")
        size, kind = struct.unpack_from("<II", data, position)
        if position + 8 + size > len(data):
            raise AssetError(f"the GLB file's chunk {len(chunks)} says it is {count_text(size)} bytes but only "
                             f"{count_text(len(data) - position - 8)} bytes follow its header")
        chunks.append((kind, position + 8, size))
        position += 8 + size
    if not chunks or chunks[0][0] != _JSON_CHUNK:
        raise AssetError("the GLB file's first chunk is not its JSON chunk")
    _, start, size = chunks[0]
    if size > MAX_GLB_JSON_BYTES:
        raise MeshTooLargeError(f"the GLB file's JSON chunk is {count_text(size)} bytes; at most "
                                f"{count_text(MAX_GLB_JSON_BYTES)} are read")
    try:
        header = json.loads(data[start:start + size].decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise AssetError(f"the GLB file's JSON chunk is not valid JSON ({type(exc).__name__}: {exc})"[:300]) from None
    bins = [(s, n) for kind, s, n in chunks[1:] if kind == _BIN_CHUNK]
    if len(bins) > 1:
        raise AssetError(f"the GLB file has {len(bins)} BIN chunks; a GLB has at most one")
    binary = data[bins[0][0]:bins[0][0] + bins[0][1]] if bins else None
    return _dict(header, "JSON chunk"), binary


def _buffer_lengths(header: dict[str, Any], binary: bytes | None) -> list[int]:
    """The real length of each buffer: the BIN chunk's, or its data URI's decoded bytes."""
    lengths = []
    for k, buffer in enumerate(_list(header.get("buffers", []), "buffers")):
        buffer = _dict(buffer, f"buffer {k}")
        declared = _int(buffer.get("byteLength"), f"buffer {k}'s byteLength")
        uri = buffer.get("uri")
        if uri is None:
            if k != 0 or binary is None:
                raise AssetError(f"the GLB file's buffer {k} has no uri and is not the BIN chunk "
                                 f"({'no BIN chunk' if binary is None else 'only buffer 0 can be'})")
            real, source = len(binary), "its BIN chunk holds"
        elif isinstance(uri, str) and uri.startswith("data:") and ";base64," in uri:
            try:
                real = len(base64.b64decode(uri.split(";base64,", 1)[1], validate=True))
            except (binascii.Error, ValueError):
                raise AssetError(f"the GLB file's buffer {k} has a data URI that is not base64") from None
            source = "its data URI holds"
        else:
            raise AssetError(f"the GLB file's buffer {k} refers to another file ({str(uri)[:60]!r}); "
                             "only the GLB's own BIN chunk and data URIs can be read")
        if declared > real:
            raise AssetError(f"the GLB file's buffer {k} declares {count_text(declared)} bytes but {source} "
                             f"{count_text(real)}")
        lengths.append(real)
    return lengths


def _check_accessors(header: dict[str, Any], buffers: list[int]) -> list[int]:
    """Every buffer view inside its buffer, every accessor inside its view; returns each accessor's count."""
    views = _list(header.get("bufferViews", []), "bufferViews")
    total = sum(buffers)
    view_bytes = 0
    for k, view in enumerate(views):
        view = _dict(view, f"buffer view {k}")
        _item(_list(header.get("buffers", []), "buffers"), view.get("buffer"), f"buffer view {k}'s buffer",
              "buffers")
        offset = _int(view.get("byteOffset", 0), f"buffer view {k}'s byteOffset")
        size = _int(view.get("byteLength"), f"buffer view {k}'s byteLength")
        have = buffers[view["buffer"]]
        if offset + size > have:
            raise AssetError(f"the GLB file's buffer view {k} covers bytes {count_text(offset)} to "
                             f"{count_text(offset + size)} of buffer {view['buffer']}, which holds {count_text(have)}")
        if "byteStride" in view:
            _int(view["byteStride"], f"buffer view {k}'s byteStride", 1)
        view_bytes += size
    # trimesh copies every view and every accessor: together they may not be more than the data there is
    if view_bytes > total:
        raise AssetError(f"the GLB file's buffer views add up to {count_text(view_bytes)} bytes, more than its "
                         f"{count_text(total)} bytes of buffers")
    counts = []
    accessor_bytes = 0
    for k, accessor in enumerate(_list(header.get("accessors", []), "accessors")):
        accessor = _dict(accessor, f"accessor {k}")
        count = _int(accessor.get("count"), f"accessor {k}'s count")
        component = accessor.get("componentType")
        kind = accessor.get("type")
        if component not in _COMPONENT_BYTES or kind not in _TYPE_COMPONENTS:
            raise AssetError(f"the GLB file's accessor {k} has componentType {component!r} and type {kind!r} "
                             f"(allowed: {sorted(_COMPONENT_BYTES)}; {', '.join(_TYPE_COMPONENTS)})")
        if "bufferView" not in accessor or "sparse" in accessor:
            raise AssetError(f"the GLB file's accessor {k} has no buffer view of its own (sparse or compressed "
                             "data is not supported)")
        view = _item(views, accessor["bufferView"], f"accessor {k}'s bufferView", "buffer views")
        element = _COMPONENT_BYTES[component] * _TYPE_COMPONENTS[kind]
        offset = _int(accessor.get("byteOffset", 0), f"accessor {k}'s byteOffset")
        stride = view.get("byteStride", element)
        if stride < element:
            raise AssetError(f"the GLB file's buffer view {accessor['bufferView']} has byteStride {stride}, less "
                             f"than the {element} bytes of accessor {k}'s items")
        need = offset + (count - 1) * stride + element if count else offset
        if need > view["byteLength"]:
            raise AssetError(f"the GLB file's accessor {k} declares {count_text(count)} {kind} "
                             f"{_COMPONENT_NAMES[component]} items ({count_text(need)} bytes) but its buffer view "
                             f"{accessor['bufferView']} holds {count_text(view['byteLength'])} bytes")
        accessor_bytes += count * element
        counts.append(count)
    if accessor_bytes > total:
        raise AssetError(f"the GLB file's accessors add up to {count_text(accessor_bytes)} bytes, more than its "
                         f"{count_text(total)} bytes of buffers")
    return counts


def _mesh_sizes(header: dict[str, Any], counts: list[int]) -> list[tuple[int, int]]:
    """(triangles, vertices) of each mesh, all its primitives together, as trimesh makes them."""
    sizes = []
    for k, mesh in enumerate(_list(header.get("meshes", []), "meshes")):
        mesh = _dict(mesh, f"mesh {k}")
        triangles = vertices = 0
        for j, primitive in enumerate(_list(mesh.get("primitives", []), f"mesh {k}'s primitives")):
            primitive = _dict(primitive, f"mesh {k}'s primitive {j}")
            attributes = _dict(primitive.get("attributes", {}), f"mesh {k}'s primitive {j}'s attributes")
            if any(name in _dict(primitive.get("extensions", {}), "extensions") for name in _UNSUPPORTED_EXTENSIONS):
                raise AssetError(f"the GLB file's mesh {k} is compressed ({', '.join(_UNSUPPORTED_EXTENSIONS)} are "
                                 "not supported): export it uncompressed")
            for name, index in attributes.items():
                _int(index, f"mesh {k}'s primitive {j}'s attribute {name}")
                if index >= len(counts):
                    raise AssetError(f"the GLB file's mesh {k}'s attribute {name} is accessor {index}, but it has "
                                     f"{len(counts)} accessors")
            if "POSITION" not in attributes:
                continue
            n = counts[attributes["POSITION"]]
            if "indices" in primitive:
                index = _int(primitive["indices"], f"mesh {k}'s primitive {j}'s indices")
                if index >= len(counts):
                    raise AssetError(f"the GLB file's mesh {k}'s indices are accessor {index}, but it has "
                                     f"{len(counts)} accessors")
                corners = counts[index]
            else:
                corners = n
            mode = primitive.get("mode", _TRIANGLES)
            vertices += n
            if mode == _TRIANGLES:
                triangles += corners // 3
            elif mode == _STRIP:
                triangles += max(corners - 2, 0)
        sizes.append((triangles, vertices))
    return sizes


def _placements(header: dict[str, Any]) -> dict[int, int]:
    """How many nodes of the scene trimesh draws place each mesh (the node tree walked from its roots)."""
    if "scenes" not in header:
        return {}  # trimesh places nothing without a scene
    scenes = _list(header["scenes"], "scenes")
    scene = _item(scenes, header.get("scene", 0), "scene", "scenes")
    nodes = _list(header.get("nodes", []), "nodes")
    placed: dict[int, int] = {}
    seen: set[int] = set()
    stack = list(_list(scene.get("nodes", []), "scene's nodes"))
    while stack:
        index = stack.pop()
        node = _item(nodes, index, "node reference", "nodes")
        if index in seen:
            raise AssetError(f"the GLB file's node {index} is reached twice from the scene's roots: glTF nodes form "
                             "a tree (each node has at most one parent)")
        seen.add(index)
        if "mesh" in node:
            mesh = _int(node["mesh"], f"node {index}'s mesh")
            placed[mesh] = placed.get(mesh, 0) + 1
        stack.extend(_list(node.get("children", []), f"node {index}'s children"))
    return placed


def _check_glb(data: bytes, max_triangles: int | None) -> bytes:
    header, binary = _read_glb(data)
    required = _list(header.get("extensionsRequired", []), "extensionsRequired")
    unsupported = [name for name in required if name in _UNSUPPORTED_EXTENSIONS]
    if unsupported:
        raise AssetError(f"the GLB file requires {', '.join(map(str, unsupported))} (compressed geometry), which is "
                         "not supported: export it uncompressed")
    buffers = _buffer_lengths(header, binary)
    counts = _check_accessors(header, buffers)
    sizes = _mesh_sizes(header, counts)
    placed = _placements(header)
    for mesh in placed:
        if mesh >= len(sizes):
            raise AssetError(f"the GLB file's nodes place mesh {mesh}, but it has {len(sizes)} meshes")
    triangles = sum(sizes[m][0] * n for m, n in placed.items())
    vertices = sum(sizes[m][1] * n for m, n in placed.items())
    if max_triangles is not None and (triangles > max_triangles or vertices > 3 * max_triangles):
        over, limit, unit = ((triangles, max_triangles, "triangles") if triangles > max_triangles
                             else (vertices, 3 * max_triangles, "vertices"))
        biggest = max(placed, key=lambda m: sizes[m][0 if unit == "triangles" else 1] * placed[m])
        size = sizes[biggest][0 if unit == "triangles" else 1]
        singular = {"triangles": "triangle", "vertices": "vertex"}[unit]
        if len(placed) == 1:
            how = (f"places its {count_text(size)}-{singular} mesh in {count_text(placed[biggest])} "
                   f"node{'s' if placed[biggest] != 1 else ''}")
        else:
            how = (f"places {len(placed)} meshes in {count_text(sum(placed.values()))} nodes (the most: mesh "
                   f"{biggest}, {count_text(size)} {unit} in {count_text(placed[biggest])} "
                   f"node{'s' if placed[biggest] != 1 else ''})")
        note = "" if unit == "triangles" else f" (3 per triangle of the {count_text(max_triangles)}-triangle limit)"
        raise MeshTooLargeError(f"the GLB file {how}: {count_text(over)} {unit}; the limit is "
                                f"{count_text(limit)}{note}")
    return _without_materials(header, binary)


def _without_materials(header: dict[str, Any], binary: bytes | None) -> bytes:
    """The GLB rebuilt from `header` without images, textures and materials, so nothing is decoded.

    A primitive that had a material loses its COLOR_0 too: trimesh kept such colors aside (not as the
    mesh's vertex colors), and the mesh loads as it did before.
    """
    clean = {key: value for key, value in header.items() if key not in _MATERIAL_KEYS}
    meshes = []
    for mesh in clean.get("meshes", []):
        primitives = []
        for primitive in mesh.get("primitives", []):
            primitive = dict(primitive)
            if "material" in primitive:
                del primitive["material"]
                primitive["attributes"] = {k: v for k, v in primitive.get("attributes", {}).items() if k != "COLOR_0"}
            primitives.append(primitive)
        meshes.append({**mesh, "primitives": primitives})
    if meshes:
        clean["meshes"] = meshes
    text = json.dumps(clean, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    chunks = struct.pack("<II", len(text), _JSON_CHUNK) + text
    if binary is not None:
        chunks += struct.pack("<II", len(binary) + (-len(binary) % 4), _BIN_CHUNK) + binary + b"\0" * (-len(binary) % 4)
    return _GLB_MAGIC + struct.pack("<II", 2, 12 + len(chunks)) + chunks

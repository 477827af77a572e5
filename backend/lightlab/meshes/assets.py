"""Mesh files: the assets shipped with the lab and the ones uploaded to it, loaded with trimesh.

A shipped asset is addressed by its file's stem (`teapot` for `assets/teapot.obj`); an uploaded
mesh by its content id (the sha256 of the file), stored as the arrays the renderers use so that
every renderer, the browser included, draws the same data. A file is checked (`files.check_mesh_file`)
before trimesh reads it, so that what it declares cannot make trimesh allocate past the limits.

Uploads are stored as compressed `.npz` (float32 where that is exact, int32 indices) within a quota:
the oldest uploads that no scene refers to are evicted first (by file modification time, which a
new upload of the same file renews).
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import io
import os
import re
import shutil
import tempfile
import time
from collections.abc import Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
from numpy.typing import NDArray

from ..resources import package_path
from .files import AssetError, MeshTooLargeError, check_mesh_file, count_text
from .mesh import Mesh

__all__ = ["ASSET_NAME", "DEFAULT_LIBRARY", "FORMATS", "SHIPPED_DIR", "AssetError", "AssetLibrary",
           "MeshTooLargeError", "UploadQuotaError", "content_id", "load_mesh_file"]

SHIPPED_DIR = package_path("assets")
"""The meshes shipped with the lab (package data); scripts/gen_teapot.py and scripts/gen_gem.py write there."""
FORMATS = ("obj", "stl", "ply", "off", "glb")
ASSET_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,199}")
"""An asset's name, matched whole (`re.fullmatch`): a shipped file's stem or an upload's id."""
_ID = re.compile(r"[0-9a-f]{64}")
_ARRAYS = ("positions", "normals", "indices")
STALE_TEMPORARY_S = 60.0
"""A `.<id>.*.npz` temporary older than this is left from a crash: a write takes far less."""


class UploadQuotaError(AssetError):
    """An upload that cannot be stored: the quota is full of meshes that scenes refer to, or the disk is."""


def load_mesh_file(data: bytes, file_type: str, max_triangles: int | None = None) -> Mesh:
    """Parse a mesh file with trimesh into a `Mesh` (vertex normals from trimesh where it has none).

    Raises `AssetError` for an unsupported type, a broken or hostile file (sizes it does not hold,
    indices out of range, NaN or infinite values) or one without triangles, and `MeshTooLargeError`
    past `max_triangles` (checked on what the file declares before trimesh reads it, and again after).
    A GLB's images, textures and materials are never read.
    """
    kind = file_type.lower().lstrip(".")
    if kind not in FORMATS:
        raise AssetError(f"unsupported mesh format {file_type!r} (allowed: {', '.join(FORMATS)})")
    what = kind.upper()
    data = check_mesh_file(data, kind, max_triangles)
    try:
        # Not force="mesh": that drops the normals the file has. A scene (GLB) is flattened with
        # its node transforms applied.
        loaded: object = trimesh.load(io.BytesIO(data), file_type=kind, process=False)
        del data
        if isinstance(loaded, trimesh.Scene):
            loaded = loaded.to_geometry() if len(loaded.geometry) else None
        if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
            raise AssetError(f"the {what} file holds no triangles")
        positions = np.asarray(loaded.vertices, dtype=np.float64).reshape(-1, 3)
        indices = np.asarray(loaded.faces, dtype=np.int64).reshape(-1, 3)
        if max_triangles is not None and len(indices) > max_triangles:
            raise MeshTooLargeError(f"the mesh has {count_text(len(indices))} triangles; "
                                    f"the limit is {count_text(max_triangles)}")
        if int(indices.min()) < 0 or int(indices.max()) >= len(positions):
            raise AssetError(f"the {what} file has triangles whose vertex indices are outside "
                             f"0..{len(positions) - 1}")
        if not np.all(np.isfinite(positions)):
            raise AssetError(f"the {what} file has vertex positions that are NaN or infinite")
        normals = np.asarray(loaded.vertex_normals, dtype=np.float64).reshape(-1, 3)
        colors = None
        visual = getattr(loaded, "visual", None)
        if visual is not None and getattr(visual, "kind", None) == "vertex":
            vc = np.asarray(visual.vertex_colors, dtype=np.float64)
            if vc.shape == (len(positions), 4):
                colors = vc / 255.0
    except AssetError:
        raise
    except IndexError as exc:  # trimesh indexes its vertices with the file's face indices
        raise AssetError(f"the {what} file has a face whose vertex index is outside its vertices ({exc})") from None
    except Exception as exc:  # trimesh raises many kinds of error for a broken or hostile file
        detail = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        raise AssetError(f"cannot read the {what} file ({detail})"[:500]) from None
    if not np.all(np.isfinite(normals)) or (colors is not None and not np.all(np.isfinite(colors))):
        raise AssetError(f"the {what} file has normals or colors that are NaN or infinite")
    return Mesh(positions=positions, normals=normals, indices=indices, colors=colors)


def content_id(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _narrowed(values: NDArray[np.float64]) -> NDArray[Any]:
    """float32 when every value survives the round trip exactly, else the float64 values."""
    with np.errstate(over="ignore"):
        single = values.astype(np.float32)
    return single if np.array_equal(single.astype(np.float64), values) else values


def _npz_bytes(mesh: Mesh) -> bytes:
    arrays: dict[str, NDArray[Any]] = {"positions": _narrowed(mesh.positions), "normals": _narrowed(mesh.normals)}
    small = mesh.indices.size == 0 or int(mesh.indices.max()) < 2**31
    arrays["indices"] = mesh.indices.astype(np.int32) if small else mesh.indices
    if mesh.colors is not None:
        arrays["colors"] = _narrowed(mesh.colors)
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)  # type: ignore[arg-type]
    return buffer.getvalue()


def _damaged(name: str, detail: str) -> AssetError:
    return AssetError(f"the stored mesh {name} is damaged ({detail}): upload its file again")


def read_stored_mesh(path: Path, name: str) -> Mesh:
    """A stored upload (compressed or not, float32 or float64) as float64/int64 arrays.

    Raises `AssetError` saying the stored mesh is damaged for a file that is not what `store_upload`
    writes: truncated, not a zip, arrays missing or of the wrong kind or shape, indices out of range,
    values that are NaN or infinite.
    """
    try:
        with np.load(path, allow_pickle=False) as stored:
            if not isinstance(stored, np.lib.npyio.NpzFile):
                raise _damaged(name, "not an .npz archive")
            missing = [key for key in _ARRAYS if key not in stored.files]
            extra = sorted(set(stored.files) - {*_ARRAYS, "colors"})
            if missing or extra:
                raise _damaged(name, f"arrays missing: {missing}, unexpected: {extra}")
            arrays = {key: stored[key] for key in stored.files}
    except AssetError:
        raise
    except Exception as exc:  # zipfile, zlib and numpy each raise their own kind for a broken file
        raise _damaged(name, f"{type(exc).__name__}: {exc}"[:200]) from None
    positions, normals, indices = arrays["positions"], arrays["normals"], arrays["indices"]
    colors = arrays.get("colors")
    n = len(positions) if positions.ndim else 0
    for key, shape in (("positions", (n, 3)), ("normals", (n, 3)), ("colors", (n, 4))):
        value = arrays.get(key)
        if value is not None and (value.dtype.kind != "f" or value.shape != shape):
            raise _damaged(name, f"{key} are {value.dtype} of shape {value.shape}, not floats of shape {shape}")
    if indices.dtype.kind not in "iu" or indices.ndim != 2 or indices.shape[1:] != (3,):
        raise _damaged(name, f"indices are {indices.dtype} of shape {indices.shape}, not integers of shape (m, 3)")
    if indices.size and (int(indices.min()) < 0 or int(indices.max()) >= n):
        raise _damaged(name, f"indices outside 0..{n - 1}")
    if not all(np.all(np.isfinite(v)) for v in (positions, normals, colors) if v is not None):
        raise _damaged(name, "values that are NaN or infinite")
    return Mesh(positions.astype(np.float64, copy=False), normals.astype(np.float64, copy=False),
                indices.astype(np.int64, copy=False), None if colors is None else colors.astype(np.float64, copy=False))


@dataclass
class AssetLibrary:
    """Resolves `{"asset": name}`: shipped files by stem, uploads by content id."""

    shipped_dir: Path = SHIPPED_DIR
    upload_dir: Path | None = None
    _cache: dict[str, Mesh] = field(default_factory=dict, repr=False)
    _swept: bool = field(default=False, repr=False)

    def shipped_names(self) -> list[str]:
        return sorted(p.stem for p in self.shipped_dir.iterdir() if p.suffix.lstrip(".").lower() in FORMATS)

    def resolve(self, name: str) -> Mesh:
        """The mesh called `name`; raises `AssetError` naming what exists when there is none.

        The name is checked whole against `ASSET_NAME` before any file is looked at.
        """
        if not isinstance(name, str) or ASSET_NAME.fullmatch(name) is None:
            # refused before any file is looked at, the shipped folder's listing included
            raise AssetError(f"unknown asset {name!r}: an asset's name is a letter or digit then up to 199 "
                             "letters, digits, '_', '.' or '-' (a shipped mesh's name or an uploaded mesh's id)")
        if name in self._cache:
            return self._cache[name]
        mesh = self._load(name)
        self._cache[name] = mesh
        return mesh

    def _load(self, name: str) -> Mesh:
        if _ID.fullmatch(name) and self.upload_dir is not None:
            stored = self.upload_dir / f"{name}.npz"
            if stored.is_file():
                return read_stored_mesh(stored, name)
        for kind in FORMATS:
            path = self.shipped_dir / f"{name}.{kind}"
            if path.is_file() and path.parent == self.shipped_dir:
                return load_mesh_file(path.read_bytes(), kind)
        raise AssetError(f"unknown asset {name!r} (shipped: {', '.join(self.shipped_names())}; "
                         "or the id of an uploaded mesh)")

    def _stored(self) -> list[tuple[float, str, int]]:
        """(modification time, id, bytes) of every stored upload."""
        if self.upload_dir is None or not self.upload_dir.is_dir():
            return []
        found = []
        for entry in os.scandir(self.upload_dir):
            if entry.name.endswith(".npz") and _ID.fullmatch(entry.name[:-4]):
                with contextlib.suppress(FileNotFoundError):  # evicted by another process meanwhile
                    info = entry.stat()
                    found.append((info.st_mtime, entry.name[:-4], info.st_size))
        return found

    def cached_bytes(self) -> int:
        """The bytes of the meshes this library keeps decoded (what a worker's bound on them counts)."""
        return sum(mesh.nbytes for mesh in self._cache.values())

    def upload_bytes(self) -> int:
        """The bytes the stored uploads take on disk."""
        return sum(size for _, _, size in self._stored())

    def _sweep_temporaries(self) -> None:
        """Remove the temporaries a crashed write left (only old ones: a new one is a write in progress)."""
        assert self.upload_dir is not None
        if self._swept:
            return
        self._swept = True
        now = time.time()
        for path in self.upload_dir.glob(".*.npz"):
            with contextlib.suppress(OSError):
                if now - path.stat().st_mtime > STALE_TEMPORARY_S:
                    path.unlink()

    def _make_room(self, ident: str, size: int, quota_bytes: int | None, referenced: Collection[str],
                   min_free_bytes: int) -> None:
        assert self.upload_dir is not None
        free = shutil.disk_usage(self.upload_dir).free
        if free - size < min_free_bytes:
            raise UploadQuotaError(f"the disk of the upload folder has {count_text(free)} bytes free; storing this "
                                   f"mesh ({count_text(size)} bytes) would leave less than the "
                                   f"{count_text(min_free_bytes)} bytes that must stay free")
        if quota_bytes is None:
            return
        if size > quota_bytes:
            raise UploadQuotaError(f"the mesh takes {count_text(size)} bytes stored, more than the whole upload "
                                   f"quota of {count_text(quota_bytes)} bytes")
        stored = [entry for entry in self._stored() if entry[1] != ident]
        used = sum(entry[2] for entry in stored)
        for _, victim, victim_size in sorted(entry for entry in stored if entry[1] not in referenced):
            if used + size <= quota_bytes:
                break
            with contextlib.suppress(FileNotFoundError):
                (self.upload_dir / f"{victim}.npz").unlink()
            self._cache.pop(victim, None)
            used -= victim_size
        if used + size > quota_bytes:
            raise UploadQuotaError(f"the upload quota of {count_text(quota_bytes)} bytes is full: "
                                   f"{count_text(used)} bytes are meshes that presets or exercises use, and this "
                                   f"mesh needs {count_text(size)} bytes; delete the scenes that use uploads no "
                                   "longer needed")

    def _write(self, ident: str, blob: bytes) -> None:
        assert self.upload_dir is not None
        # A temporary file of its own per write (two uploads of one file may race), made durable,
        # then renamed: a crash never leaves half a mesh under its id, and a failure no temporary.
        handle, temporary = tempfile.mkstemp(dir=self.upload_dir, prefix=f".{ident}.", suffix=".npz")
        try:
            with os.fdopen(handle, "wb") as out:
                out.write(blob)
                out.flush()
                os.fsync(out.fileno())
            os.replace(temporary, self.upload_dir / f"{ident}.npz")
        except BaseException as exc:
            with contextlib.suppress(OSError):
                os.unlink(temporary)
            if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):
                raise UploadQuotaError(f"the disk of the upload folder is full ({exc.strerror})") from None
            raise

    def store_copy(self, ident: str, blob: bytes, *, quota_bytes: int | None = None,
                   keep: Collection[str] = frozenset()) -> None:
        """Keep a stored upload's bytes (as `store_upload` wrote them, from the shared store) in this
        library's folder, which is then a cache: past `quota_bytes` the oldest copies not in `keep` go."""
        if self.upload_dir is None or not _ID.fullmatch(ident):
            raise AssetError(f"cannot keep {ident!r} here: not an upload id, or no upload folder")
        self.upload_dir.mkdir(parents=True, exist_ok=True)
        self._sweep_temporaries()
        with contextlib.suppress(UploadQuotaError):  # a cache may run over its size for what is in use
            self._make_room(ident, len(blob), quota_bytes, {*keep, ident}, 0)
        self._write(ident, blob)
        self._cache.pop(ident, None)

    def store_upload(self, data: bytes, file_type: str, max_triangles: int | None = None, *,
                     quota_bytes: int | None = None, referenced: Collection[str] = frozenset(),
                     min_free_bytes: int = 0) -> tuple[str, Mesh]:
        """Parse (see `load_mesh_file`) and store an uploaded file under its content id.

        The stored arrays load back (`resolve`) identical to the parsed ones. A store of the same file
        that is intact is kept (its time renewed); a damaged one is replaced. Past `quota_bytes` the
        oldest stored uploads whose ids are not in `referenced` are evicted until the new one fits;
        raises `UploadQuotaError` when it cannot fit, or when the disk would keep less than
        `min_free_bytes` free.
        """
        if self.upload_dir is None:
            raise AssetError("this library has no upload folder")
        mesh = load_mesh_file(data, file_type, max_triangles)
        ident = content_id(data)
        self.upload_dir.mkdir(parents=True, exist_ok=True)
        self._sweep_temporaries()
        target = self.upload_dir / f"{ident}.npz"
        if target.is_file():
            try:
                read_stored_mesh(target, ident)
            except AssetError:
                pass  # damaged: written again below
            else:
                with contextlib.suppress(FileNotFoundError):
                    os.utime(target)
                self._cache[ident] = mesh
                return ident, mesh
        blob = _npz_bytes(mesh)
        self._make_room(ident, len(blob), quota_bytes, referenced, min_free_bytes)
        self._write(ident, blob)
        self._cache[ident] = mesh
        return ident, mesh


DEFAULT_LIBRARY = AssetLibrary()

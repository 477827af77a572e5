"""Mesh files: the assets shipped with the lab and the ones uploaded to it, loaded with trimesh.

A shipped asset is addressed by its file's stem (`teapot` for `assets/teapot.obj`); an uploaded
mesh by its content id (the sha256 of the file), stored as the arrays the renderers use so that
every renderer, the browser included, draws the same data.
"""

from __future__ import annotations

import hashlib
import io
import os
import re
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from .mesh import Mesh

SHIPPED_DIR = Path(__file__).resolve().parents[1] / "assets"
FORMATS = ("obj", "stl", "ply", "off", "glb")
_ID = re.compile(r"^[0-9a-f]{64}$")


class AssetError(ValueError):
    """A mesh file that cannot be used; the message says why."""


class MeshTooLargeError(AssetError):
    """A mesh file over the triangle limit."""


def load_mesh_file(data: bytes, file_type: str, max_triangles: int | None = None) -> Mesh:
    """Parse a mesh file with trimesh into a `Mesh` (vertex normals from trimesh where it has none).

    Raises `AssetError` for an unsupported type, a broken or hostile file (indices out of range,
    NaN or infinite values) or one without triangles, and `MeshTooLargeError` past `max_triangles`.
    """
    kind = file_type.lower().lstrip(".")
    if kind not in FORMATS:
        raise AssetError(f"unsupported mesh format {file_type!r} (allowed: {', '.join(FORMATS)})")
    what = kind.upper()
    try:
        # Not force="mesh": that drops the normals the file has. A scene (GLB) is flattened with
        # its node transforms applied.
        loaded: object = trimesh.load(io.BytesIO(data), file_type=kind, process=False)
        if isinstance(loaded, trimesh.Scene):
            loaded = loaded.to_geometry() if len(loaded.geometry) else None
        if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
            raise AssetError(f"the {what} file holds no triangles")
        positions = np.asarray(loaded.vertices, dtype=np.float64).reshape(-1, 3)
        indices = np.asarray(loaded.faces, dtype=np.int64).reshape(-1, 3)
        if max_triangles is not None and len(indices) > max_triangles:
            raise MeshTooLargeError(f"the mesh has {len(indices)} triangles; the limit is {max_triangles}")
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
    except Exception as exc:  # trimesh raises many kinds of error for a broken or hostile file
        detail = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        raise AssetError(f"cannot read the {what} file ({detail})") from None
    if not np.all(np.isfinite(normals)) or (colors is not None and not np.all(np.isfinite(colors))):
        raise AssetError(f"the {what} file has normals or colors that are NaN or infinite")
    return Mesh(positions=positions, normals=normals, indices=indices, colors=colors)


def content_id(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


@dataclass
class AssetLibrary:
    """Resolves `{"asset": name}`: shipped files by stem, uploads by content id."""

    shipped_dir: Path = SHIPPED_DIR
    upload_dir: Path | None = None
    _cache: dict[str, Mesh] = field(default_factory=dict, repr=False)

    def shipped_names(self) -> list[str]:
        return sorted(p.stem for p in self.shipped_dir.iterdir() if p.suffix.lstrip(".").lower() in FORMATS)

    def resolve(self, name: str) -> Mesh:
        """The mesh called `name`; raises `AssetError` naming what exists when there is none."""
        if name in self._cache:
            return self._cache[name]
        mesh = self._load(name)
        self._cache[name] = mesh
        return mesh

    def _load(self, name: str) -> Mesh:
        if _ID.match(name) and self.upload_dir is not None:
            stored = self.upload_dir / f"{name}.npz"
            if stored.exists():
                with np.load(stored) as z:
                    colors = z["colors"] if "colors" in z.files else None
                    return Mesh(z["positions"], z["normals"], z["indices"], colors)
        for kind in FORMATS:
            path = self.shipped_dir / f"{name}.{kind}"
            if path.is_file() and path.parent == self.shipped_dir:
                return load_mesh_file(path.read_bytes(), kind)
        raise AssetError(f"unknown asset {name!r} (shipped: {', '.join(self.shipped_names())}; "
                         "or the id of an uploaded mesh)")

    def store_upload(self, data: bytes, file_type: str, max_triangles: int | None = None) -> tuple[str, Mesh]:
        """Parse (see `load_mesh_file`) and store an uploaded file under its content id."""
        if self.upload_dir is None:
            raise AssetError("this library has no upload folder")
        mesh = load_mesh_file(data, file_type, max_triangles)
        ident = content_id(data)
        self.upload_dir.mkdir(parents=True, exist_ok=True)
        target = self.upload_dir / f"{ident}.npz"
        if not target.exists():
            arrays = {"positions": mesh.positions, "normals": mesh.normals, "indices": mesh.indices}
            if mesh.colors is not None:
                arrays["colors"] = mesh.colors
            # A temporary file of its own per write (two uploads of one file may race), made
            # durable, then renamed: a crash never leaves half a mesh under its id.
            with tempfile.NamedTemporaryFile(dir=self.upload_dir, prefix=f".{ident}.", suffix=".npz",
                                             delete=False) as tmp:
                np.savez(tmp, **arrays)  # type: ignore[arg-type]
                tmp.flush()
                os.fsync(tmp.fileno())
            os.replace(tmp.name, target)
        self._cache[ident] = mesh
        return ident, mesh


DEFAULT_LIBRARY = AssetLibrary()

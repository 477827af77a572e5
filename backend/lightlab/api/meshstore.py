"""Meshes as the server hands them out: triangle counts for the scene limits, and the arrays as JSON.

The counts are small and kept for many meshes; an upload's count is read from the headers of its
stored arrays, without loading them. The JSON of a mesh is built in a render worker
(`MeshJsonJob`, gzip-compressed there) and kept here in an LRU bounded in bytes. Names are checked
with a full match before any file is touched.
"""

from __future__ import annotations

import json
import re
import threading
import zipfile
from collections import OrderedDict
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
from sqlalchemy import select
from sqlalchemy.orm import Session

from ..db.models import Exercise, ExerciseVersion, Preset, PresetVersion
from ..meshes import AssetError, AssetLibrary, Mesh
from ..meshes.assets import SHIPPED_DIR

NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,199}")  # always used with fullmatch
UPLOAD_ID = re.compile(r"[0-9a-f]{64}")


def is_mesh_name(name: str) -> bool:
    return NAME_PATTERN.fullmatch(name) is not None


class ByteLRU:
    """A thread-safe LRU of bytes values, bounded by their total size."""

    def __init__(self, max_bytes: int) -> None:
        self.max_bytes = max_bytes
        self._items: OrderedDict[str, bytes] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()

    def get(self, key: str) -> bytes | None:
        with self._lock:
            value = self._items.get(key)
            if value is not None:
                self._items.move_to_end(key)
            return value

    def put(self, key: str, value: bytes) -> None:
        with self._lock:
            if len(value) > self.max_bytes:
                return
            old = self._items.pop(key, None)
            self._bytes -= len(old) if old is not None else 0
            self._items[key] = value
            self._bytes += len(value)
            while self._bytes > self.max_bytes:
                _, evicted = self._items.popitem(last=False)
                self._bytes -= len(evicted)

    def stats(self) -> dict[str, int]:
        with self._lock:
            return {"entries": len(self._items), "bytes": self._bytes, "max_bytes": self.max_bytes}


def mesh_json(ident: str, mesh: Mesh) -> bytes:
    """`{"id", "vertex_count", "triangle_count", "positions", "normals", "indices", "colors"}` as UTF-8 JSON.

    Floats are written exactly (shortest round-trip form of the float64 values).
    """
    body = {
        "id": ident,
        "vertex_count": mesh.vertex_count,
        "triangle_count": mesh.triangle_count,
        "positions": mesh.positions.tolist(),
        "normals": mesh.normals.tolist(),
        "indices": mesh.indices.tolist(),
        "colors": None if mesh.colors is None else mesh.colors.tolist(),
    }
    return json.dumps(body, separators=(",", ":"), allow_nan=False).encode()


def _stored_counts(path: Path) -> tuple[int, int]:
    """(vertices, triangles) of a stored upload, from the headers of its `positions` and `indices` arrays."""
    try:
        with zipfile.ZipFile(path) as archive:
            shapes = {}
            for name in ("positions", "indices"):
                with archive.open(f"{name}.npy") as member:
                    version = np.lib.format.read_magic(member)
                    read_header = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                                   else np.lib.format.read_array_header_2_0)
                    shape, _, _ = read_header(member)  # the header only, not the array
                    shapes[name] = shape
    except (OSError, KeyError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise AssetError(f"the stored mesh {path.stem} is damaged ({type(exc).__name__}); upload its file "
                         "again") from None
    positions, indices = shapes["positions"], shapes["indices"]
    if len(positions) != 2 or len(indices) != 2 or positions[1] != 3 or indices[1] != 3:
        raise AssetError(f"the stored mesh {path.stem} is damaged (its arrays have the shapes {positions} and "
                         f"{indices}); upload its file again")
    return int(positions[0]), int(indices[0])


def referenced_uploads(session: Session, scenes: Iterable[Any] = ()) -> frozenset[str]:
    """The upload ids that a preset, an exercise (any version of either) or one of `scenes` names: those
    are never evicted by the upload quota, so that no rollback finds its mesh gone."""
    found: set[str] = set()

    def scan(value: Any) -> None:
        found.update(UPLOAD_ID.findall(json.dumps(value)))

    for value in scenes:
        scan(value)
    for column in (Preset.scene, PresetVersion.scene, Exercise.start_scene, Exercise.target_scene,
                   ExerciseVersion.start_scene, ExerciseVersion.target_scene):
        for (scene,) in session.execute(select(column)):
            scan(scene)
    return frozenset(found)


class MeshStore:
    def __init__(self, upload_dir: Path, shipped_dir: Path = SHIPPED_DIR, json_cache_bytes: int = 64 << 20) -> None:
        self.upload_dir = upload_dir
        self.shipped_dir = shipped_dir
        self._counts: OrderedDict[str, tuple[int, int]] = OrderedDict()
        self._counts_lock = threading.Lock()
        self.json_cache = ByteLRU(json_cache_bytes)

    def library(self) -> AssetLibrary:
        """A fresh library: shipped assets by name, uploads by id."""
        return AssetLibrary(shipped_dir=self.shipped_dir, upload_dir=self.upload_dir)

    def shipped_names(self) -> list[str]:
        return self.library().shipped_names()

    def counts(self, name: str) -> tuple[int, int]:
        """(vertex_count, triangle_count) of a mesh; raises AssetError for an unknown or damaged one."""
        with self._counts_lock:
            cached = self._counts.get(name)
            if cached is not None:
                self._counts.move_to_end(name)
                return cached
        if not is_mesh_name(name):
            raise AssetError(f"unknown asset {name!r}: a name is letters, digits, '_', '.' and '-' "
                             "(shipped: " + ", ".join(self.shipped_names()) + "; or the id of an uploaded mesh)")
        stored = self.upload_dir / f"{name}.npz"
        if UPLOAD_ID.fullmatch(name) and stored.is_file():
            counts = _stored_counts(stored)
        else:  # a shipped asset: the lab's own files, read once
            mesh = self.library().resolve(name)
            counts = (mesh.vertex_count, mesh.triangle_count)
        self.remember(name, *counts)
        return counts

    def triangles(self, name: str) -> int:
        return self.counts(name)[1]

    def remember(self, name: str, vertex_count: int, triangle_count: int) -> None:
        with self._counts_lock:
            self._counts[name] = (vertex_count, triangle_count)
            self._counts.move_to_end(name)
            while len(self._counts) > 65_536:  # about 100 bytes each
                self._counts.popitem(last=False)

    def forget(self, name: str) -> None:
        with self._counts_lock:
            self._counts.pop(name, None)

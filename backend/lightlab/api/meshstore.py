"""Meshes as the service hands them out: counts for the scene limits, and the arrays as JSON.

Both are kept in small LRU caches; a miss loads the mesh with a fresh `AssetLibrary` (so that no
mesh stays in memory past its cache entry). Names are checked before any file is touched.
"""

from __future__ import annotations

import json
import re
import threading
from collections import OrderedDict
from pathlib import Path
from typing import Any

from ..meshes import AssetLibrary, Mesh
from ..meshes.assets import SHIPPED_DIR

NAME_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,199}$")


class _LRU:
    def __init__(self, size: int) -> None:
        self.size = size
        self._items: OrderedDict[str, Any] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: str) -> Any:
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
            return None

    def put(self, key: str, value: Any) -> None:
        with self._lock:
            self._items[key] = value
            self._items.move_to_end(key)
            while len(self._items) > self.size:
                self._items.popitem(last=False)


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


class MeshStore:
    def __init__(self, upload_dir: Path, shipped_dir: Path = SHIPPED_DIR) -> None:
        self.upload_dir = upload_dir
        self.shipped_dir = shipped_dir
        self._counts = _LRU(4096)
        self._json = _LRU(16)

    def library(self) -> AssetLibrary:
        """A fresh library: shipped assets by name, uploads by id."""
        return AssetLibrary(shipped_dir=self.shipped_dir, upload_dir=self.upload_dir)

    def shipped_names(self) -> list[str]:
        return self.library().shipped_names()

    def _load(self, name: str) -> Mesh:
        """Raises AssetError (with what exists) for an unknown name."""
        mesh = self.library().resolve(name)
        self._counts.put(name, (mesh.vertex_count, mesh.triangle_count))
        return mesh

    def counts(self, name: str) -> tuple[int, int]:
        """(vertex_count, triangle_count) of a mesh; raises AssetError for an unknown name."""
        cached = self._counts.get(name)
        if cached is None:
            mesh = self._load(name)
            return mesh.vertex_count, mesh.triangle_count
        vertex_count, triangle_count = cached
        return int(vertex_count), int(triangle_count)

    def remember(self, name: str, vertex_count: int, triangle_count: int) -> None:
        self._counts.put(name, (vertex_count, triangle_count))

    def json_bytes(self, name: str) -> bytes:
        """The mesh's JSON; raises AssetError for an unknown name."""
        cached = self._json.get(name)
        if cached is None:
            cached = mesh_json(name, self._load(name))
            self._json.put(name, cached)
        assert isinstance(cached, bytes)
        return cached

"""Meshes as the server hands them out: uploads kept in the database, triangle counts for the scene
limits, and the arrays as JSON.

An upload is parsed and stored by a render worker in this replica's upload folder, then saved in the
database (`meshes`), which every replica shares: the folder is only this replica's cache of it.
Before a job that names an upload runs, `ensure_local` copies it from the database into the folder
if it is not there (the workers read it from the folder). The upload quota is the database's: past
it the oldest upload no preset, exercise or lesson names is removed first.

The counts are small and kept for many meshes; an upload's count comes from its row (no blob read).
The JSON of a mesh is built in a render worker (`MeshJsonJob`, gzip-compressed there) and kept here in
an LRU bounded in bytes. Names are checked with a full match before any file is touched.
"""

from __future__ import annotations

import json
import logging
import re
import threading
import zipfile
from collections import OrderedDict
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
from sqlalchemy import delete, func, select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session, sessionmaker

from ..db.models import Exercise, ExerciseVersion, Preset, PresetVersion, StoredMesh
from ..meshes import AssetError, AssetLibrary, Mesh
from ..meshes.assets import SHIPPED_DIR, UploadQuotaError
from ..meshes.files import count_text

log = logging.getLogger("lightlab.api")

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

    def drop(self, key: str) -> None:
        with self._lock:
            old = self._items.pop(key, None)
            self._bytes -= len(old) if old is not None else 0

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
    def __init__(self, upload_dir: Path, sessions: sessionmaker[Session], shipped_dir: Path = SHIPPED_DIR,
                 json_cache_bytes: int = 64 << 20, quota_bytes: int | None = None) -> None:
        self.upload_dir = upload_dir
        self.sessions = sessions
        self.shipped_dir = shipped_dir
        self.quota_bytes = quota_bytes
        self._counts: OrderedDict[str, tuple[int, int]] = OrderedDict()
        self._counts_lock = threading.Lock()
        self.json_cache = ByteLRU(json_cache_bytes)

    def library(self) -> AssetLibrary:
        """A fresh library: shipped assets by name, uploads by id (from this replica's folder)."""
        return AssetLibrary(shipped_dir=self.shipped_dir, upload_dir=self.upload_dir)

    def shipped_names(self) -> list[str]:
        return self.library().shipped_names()

    # ------------------------------------------------------------------ counts

    def counts(self, name: str) -> tuple[int, int]:
        """(vertex_count, triangle_count) of a mesh; raises AssetError for an unknown or damaged one.

        An upload's counts are asked of the database every time (one row by its key): another replica's
        quota may have removed it, and then no replica draws it any more, whatever its cache holds."""
        if not is_mesh_name(name):
            raise AssetError(f"unknown asset {name!r}: a name is letters, digits, '_', '.' and '-' "
                             "(shipped: " + ", ".join(self.shipped_names()) + "; or the id of an uploaded mesh)")
        if UPLOAD_ID.fullmatch(name):
            counts = self._upload_counts(name)
            if counts is not None:
                return counts
            self.forget(name)
            (self.upload_dir / f"{name}.npz").unlink(missing_ok=True)  # removed from the shared store
        with self._counts_lock:
            cached = self._counts.get(name)
            if cached is not None:
                self._counts.move_to_end(name)
                return cached
        mesh = self.library().resolve(name)  # a shipped asset (the lab's own files, read once), or unknown
        self.remember(name, mesh.vertex_count, mesh.triangle_count)
        return mesh.vertex_count, mesh.triangle_count

    def _upload_counts(self, ident: str) -> tuple[int, int] | None:
        with self.sessions() as session:
            row = session.execute(select(StoredMesh.vertex_count, StoredMesh.triangle_count)
                                  .where(StoredMesh.id == ident)).first()
        return None if row is None else (int(row[0]), int(row[1]))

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
        self.json_cache.drop(name)

    # ------------------------------------------------------------------ the shared store

    def save(self, ident: str, scenes: Iterable[Any] = ()) -> bool:
        """Save the upload this replica's worker just stored (`<upload_dir>/<id>.npz`) in the database;
        False when it was there already. Past the quota the oldest uploads that neither a preset, an
        exercise nor one of `scenes` (the lessons') names are removed first; raises UploadQuotaError
        when that cannot make room."""
        path = self.upload_dir / f"{ident}.npz"
        blob = path.read_bytes()
        vertex_count, triangle_count = _stored_counts(path)
        with self.sessions() as session:
            if session.execute(select(StoredMesh.id).where(StoredMesh.id == ident)).first() is not None:
                return False  # (asked by key only: the row's blob is not read)
            self._make_room(session, ident, len(blob), scenes)
            session.add(StoredMesh(id=ident, data=blob, size=len(blob), vertex_count=vertex_count,
                                   triangle_count=triangle_count))
            try:
                session.commit()
            except IntegrityError:  # another replica saved the same file meanwhile
                session.rollback()
                return False
        self.remember(ident, vertex_count, triangle_count)
        return True

    def _make_room(self, session: Session, ident: str, size: int, scenes: Iterable[Any]) -> None:
        quota = self.quota_bytes
        if quota is None:
            return
        if size > quota:
            raise UploadQuotaError(f"the mesh takes {count_text(size)} bytes stored, more than the whole upload "
                                   f"quota of {count_text(quota)} bytes")
        used = int(session.execute(select(func.coalesce(func.sum(StoredMesh.size), 0))).scalar_one())
        if used + size <= quota:
            return
        referenced = referenced_uploads(session, scenes)  # read only now: it reads every preset's versions
        victims = []
        for victim, victim_size in session.execute(select(StoredMesh.id, StoredMesh.size)
                                                   .order_by(StoredMesh.created, StoredMesh.id)):
            if used + size <= quota:
                break
            if victim in referenced or victim == ident:
                continue
            victims.append(victim)
            used -= int(victim_size)
        if used + size > quota:
            raise UploadQuotaError(f"the upload quota of {count_text(quota)} bytes is full: {count_text(used)} "
                                   f"bytes are meshes that presets, exercises or lessons use, and this mesh needs "
                                   f"{count_text(size)} bytes; delete the scenes that use uploads no longer "
                                   "needed")
        session.execute(delete(StoredMesh).where(StoredMesh.id.in_(victims)))
        for victim in victims:
            self.forget(victim)
            (self.upload_dir / f"{victim}.npz").unlink(missing_ok=True)

    def ensure_local(self, idents: Iterable[str]) -> None:
        """Each upload of `idents` in this replica's folder, copied from the database when it is not there
        (an unknown id is left alone: the job that needs it says so)."""
        wanted = [ident for ident in dict.fromkeys(idents) if UPLOAD_ID.fullmatch(ident)]
        missing = [ident for ident in wanted if not (self.upload_dir / f"{ident}.npz").is_file()]
        if not missing:
            return
        library = self.library()
        with self.sessions() as session:
            for ident in missing:
                blob = session.execute(select(StoredMesh.data).where(StoredMesh.id == ident)).scalar_one_or_none()
                if blob is not None:
                    library.store_copy(ident, bytes(blob), quota_bytes=self.quota_bytes, keep=wanted)

    def adopt_local(self) -> int:
        """Save the uploads of this replica's folder that the database lacks (a data folder from before the
        uploads moved into the database); answers how many. Damaged files are left out and said."""
        if not self.upload_dir.is_dir():
            return 0
        with self.sessions() as session:
            known = set(session.execute(select(StoredMesh.id)).scalars())
        adopted = 0
        for path in sorted(self.upload_dir.glob("*.npz")):
            ident = path.stem
            if UPLOAD_ID.fullmatch(ident) and ident not in known:
                try:
                    adopted += self.save(ident)
                except (AssetError, OSError) as exc:
                    log.warning("upload %s in %s is not adopted: %s", ident, self.upload_dir, exc)
        return adopted

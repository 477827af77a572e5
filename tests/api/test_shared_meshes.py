"""Uploaded meshes live in the database: two replicas with data folders of their own behave as one service.

Each test runs two apps on one database (an SQLite file both open, or a fresh PostgreSQL database), each
with its own data folder, as two machines would: an upload through one is drawn, served and counted by
the other; the quota is the database's; uploads of a data folder from before are adopted.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from support import small_scene

from .conftest import AUTH, SettingsFactory, assert_error

TETRAHEDRON = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def obj(k: int) -> bytes:
    """A different small mesh file for each k."""
    return TETRAHEDRON + f"v {k} {k} {k}\nf 1 2 5\n".encode()


def upload(client: TestClient, data: bytes, name: str = "mesh.obj") -> Any:
    return client.post("/api/meshes", files={"file": (name, data, "application/octet-stream")})


@pytest.fixture
def replicas(make_settings: SettingsFactory, make_client: Callable[..., TestClient], tmp_path: Path,
             database_url: str | None) -> Callable[..., tuple[TestClient, TestClient]]:
    def make(**overrides: Any) -> tuple[TestClient, TestClient]:
        url = database_url or f"sqlite:///{tmp_path / 'shared.db'}"
        return tuple(make_client(make_settings(data_dir=tmp_path / name, database_url=url, **overrides))
                     for name in ("replica-a", "replica-b"))  # type: ignore[return-value]

    return make


def test_an_upload_through_one_replica_is_drawn_and_served_by_the_other(replicas: Any, tmp_path: Path) -> None:
    a, b = replicas()
    created = upload(a, obj(1))
    assert created.status_code == 201, created.text
    ident = created.json()["id"]
    assert not (tmp_path / "replica-b" / "meshes" / f"{ident}.npz").exists()

    scene = small_scene(objects=[{"mesh": {"asset": ident}}])
    drawn = b.post("/api/render", json=scene)
    assert drawn.status_code == 200 and drawn.headers["content-type"] == "image/png", drawn.text
    assert (tmp_path / "replica-b" / "meshes" / f"{ident}.npz").exists()  # B's cache of the shared store
    served = b.get(f"/api/meshes/{ident}")
    assert served.status_code == 200 and served.json() == a.get(f"/api/meshes/{ident}").json()
    assert b.post("/api/presets", headers=AUTH, json={"slug": "uses-it", "title": "Uses it",
                                                      "scene": scene}).status_code == 201
    again = upload(b, obj(1))
    assert again.status_code == 200 and again.json()["id"] == ident  # one service: B knows it already


def stored_size(data: bytes, folder: Path) -> int:
    from lightlab.meshes import AssetLibrary

    ident, _ = AssetLibrary(upload_dir=folder).store_upload(data, "obj")
    return (folder / f"{ident}.npz").stat().st_size


def test_the_quota_is_the_databases_and_keeps_what_presets_use(replicas: Any, tmp_path: Path) -> None:
    size = max(stored_size(obj(k), tmp_path / "sizes") for k in range(1, 5))
    quota = 2 * size + size // 2  # room for two of these meshes, not three
    a, b = replicas(upload_quota_bytes=quota)
    first = upload(a, obj(1)).json()["id"]
    assert a.post("/api/presets", headers=AUTH, json={"slug": "first", "title": "First",
                                                      "scene": small_scene(objects=[{"mesh": {"asset": first}}])}
                  ).status_code == 201
    second = upload(b, obj(2))
    assert second.status_code == 201, second.text
    third = upload(a, obj(3))  # the second is unused and oldest among the unused: it makes room
    assert third.status_code == 201, third.text
    assert_error(a.get(f"/api/meshes/{second.json()['id']}"), 404)
    assert_error(b.post("/api/render", json=small_scene(objects=[{"mesh": {"asset": second.json()["id"]}}])), 422,
                 path="objects[0].mesh.asset")
    assert b.get(f"/api/meshes/{first}").status_code == 200  # used by a preset: kept
    assert a.post("/api/presets", headers=AUTH, json={"slug": "third", "title": "Third", "scene": small_scene(
        objects=[{"mesh": {"asset": third.json()["id"]}}])}).status_code == 201
    assert_error(upload(b, obj(4)), 507, contains=f"the upload quota of {quota} bytes is full")


def test_uploads_of_a_data_folder_from_before_are_adopted(make_settings: SettingsFactory,
                                                          make_client: Callable[..., TestClient],
                                                          tmp_path: Path, database_url: str | None) -> None:
    from lightlab.meshes import AssetLibrary

    old = tmp_path / "old-data"
    ident, _ = AssetLibrary(upload_dir=old / "meshes").store_upload(obj(7), "obj")
    client = make_client(make_settings(data_dir=old, database_url=database_url))
    assert client.get(f"/api/meshes/{ident}").status_code == 200
    other = make_client(make_settings(data_dir=tmp_path / "new-data", database_url=database_url or
                                      f"sqlite:///{old / 'lightlab.db'}"))
    assert other.post("/api/render", json=small_scene(objects=[{"mesh": {"asset": ident}}])).status_code == 200

"""Meshes: uploads of every format (content-addressed), the arrays as JSON, hostile files never a 500."""

from __future__ import annotations

import hashlib
import json
import struct
from collections.abc import Callable, Iterator

import httpx
import numpy as np
import pytest
import trimesh
from fastapi.testclient import TestClient

from lightlab.meshes import DEFAULT_LIBRARY
from support import small_scene

from .conftest import assert_error

TETRA_OBJ = b"""# a tetrahedron
v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
f 1 3 2
f 1 2 4
f 1 4 3
f 2 3 4
"""
MESH_KEYS = ["id", "vertex_count", "triangle_count", "positions", "normals", "indices", "colors"]


@pytest.fixture(scope="module")
def mesh_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    from lightlab.api import create_app
    from lightlab.api.config import Settings

    from .conftest import TOKEN, UNLIMITED_CLIENTS

    data = tmp_path_factory.mktemp("mesh-data")
    settings = Settings(data_dir=data, instructor_token=TOKEN, render_prestart=False, render_workers=1,
                        **UNLIMITED_CLIENTS,
                        max_upload_bytes=256 * 1024, max_upload_triangles=5000, frontend_dir=data / "none")
    with TestClient(create_app(settings), raise_server_exceptions=False) as client:
        yield client


def upload(client: TestClient, data: bytes, filename: str = "mesh.obj") -> httpx.Response:
    response: httpx.Response = client.post("/api/meshes", files={"file": (filename, data, "application/octet-stream")})
    return response


def exported(kind: str, *, colors: bool = False) -> bytes:
    mesh = trimesh.creation.icosphere(subdivisions=1)
    if colors:
        mesh.visual.vertex_colors = np.tile([200, 30, 10, 255], (len(mesh.vertices), 1)).astype(np.uint8)
    data = mesh.export(file_type=kind)
    return data if isinstance(data, bytes) else data.encode()


# --------------------------------------------------------------------------- shipped assets


@pytest.mark.parametrize("name", ["teapot", "gem"])
def test_shipped_mesh_as_json(mesh_client: TestClient, name: str) -> None:
    response = mesh_client.get(f"/api/meshes/{name}")
    assert response.status_code == 200
    body = response.json()
    assert list(body) == MESH_KEYS
    mesh = DEFAULT_LIBRARY.resolve(name)
    assert body["id"] == name
    assert body["vertex_count"] == mesh.vertex_count == len(body["positions"]) == len(body["normals"])
    assert body["triangle_count"] == mesh.triangle_count == len(body["indices"])
    assert np.array_equal(np.array(body["positions"]), mesh.positions)  # exactly the renderers' data
    assert np.array_equal(np.array(body["normals"]), mesh.normals)
    assert np.array_equal(np.array(body["indices"]), mesh.indices)
    assert body["colors"] is None
    assert all(isinstance(i, int) for i in body["indices"][0])


def test_the_shipped_meshes_are_listed_and_uploads_are_not(mesh_client: TestClient) -> None:
    assert upload(mesh_client, TETRA_OBJ + b"# listed?\n", "listed.obj").status_code == 201
    body = mesh_client.get("/api/meshes").json()
    assert body["count"] == len(body["data"])
    listed = {m["name"]: m for m in body["data"]}
    assert set(listed) == set(DEFAULT_LIBRARY.shipped_names()) >= {"teapot", "gem"}
    teapot = DEFAULT_LIBRARY.resolve("teapot")
    assert listed["teapot"] == {"name": "teapot", "vertex_count": teapot.vertex_count,
                                "triangle_count": teapot.triangle_count}


@pytest.mark.parametrize("name", ["dragon", "..%2F..%2Fetc%2Fpasswd", "teapot.obj", "a" * 64, "%00"])
def test_unknown_mesh_is_404(mesh_client: TestClient, name: str) -> None:
    assert_error(mesh_client.get(f"/api/meshes/{name}"), 404)


# --------------------------------------------------------------------------- uploads


def test_upload_obj_then_fetch_and_render_it(mesh_client: TestClient) -> None:
    response = upload(mesh_client, TETRA_OBJ, "tetra.obj")
    assert response.status_code == 201, response.text
    info = response.json()
    assert info == {"id": hashlib.sha256(TETRA_OBJ).hexdigest(), "vertex_count": 4, "triangle_count": 4}
    assert response.headers["location"] == f"/api/meshes/{info['id']}"
    again = upload(mesh_client, TETRA_OBJ, "same-file.OBJ")
    assert again.status_code == 200 and again.json() == info

    body = mesh_client.get(f"/api/meshes/{info['id']}").json()
    assert list(body) == MESH_KEYS and body["indices"] == [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    assert body["positions"][1] == [1.0, 0.0, 0.0]

    scene = small_scene(objects=[{"mesh": {"asset": info["id"]}, "transform": [{"rotate": [30, 1, 1, 0]}]}])
    rendered = mesh_client.post("/api/render", json=scene)
    assert rendered.status_code == 200, rendered.text


@pytest.mark.parametrize(("kind", "colors"), [("stl", False), ("ply", True), ("off", False), ("glb", False),
                                             ("obj", False)])
def test_every_format_uploads(mesh_client: TestClient, kind: str, colors: bool) -> None:
    response = upload(mesh_client, exported(kind, colors=colors), f"ball.{kind}")
    assert response.status_code == 201, response.text
    info = response.json()
    assert info["triangle_count"] == 80
    body = mesh_client.get(f"/api/meshes/{info['id']}").json()
    assert len(body["indices"]) == 80
    if colors:
        assert body["colors"] is not None and len(body["colors"]) == body["vertex_count"]
        assert body["colors"][0] == pytest.approx([200 / 255, 30 / 255, 10 / 255, 1.0])


HOSTILE = {
    "garbage.obj": b"\x00\x01\x02garbage\xff" * 100,
    "words.obj": b"hello world\n",
    "out-of-range.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n",
    "nan.obj": b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    "short.stl": b"\x00" * 10,
    "lying-count.stl": b"\x00" * 80 + struct.pack("<I", 10**9) + b"\x00" * 50,
    "huge-header.ply": (b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\n"
                        b"property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                        b"end_header\n" + b"\x00" * 64),
    "bad-index.ply": (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                      b"element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                      b"3 0 1 7\n"),
    "bad-index.off": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n",
    "lying.off": b"OFF\n999999999 999999999 0\n0 0 0\n",
    "garbage.glb": b"glTF\x02\x00\x00\x00" + b"\xff" * 40,
    "lying-length.glb": b"glTF" + struct.pack("<II", 2, 1000) + struct.pack("<I", 10**9) + b"JSON{}",
}


@pytest.mark.parametrize("filename", sorted(HOSTILE))
def test_broken_or_hostile_files_are_400_saying_why(mesh_client: TestClient, filename: str) -> None:
    error = assert_error(upload(mesh_client, HOSTILE[filename], filename), 400)
    assert len(error["message"]) > 10


def test_upload_errors(mesh_client: TestClient) -> None:
    assert_error(upload(mesh_client, TETRA_OBJ, "tetra.blend"), 400, "file", contains="unsupported")
    assert_error(upload(mesh_client, TETRA_OBJ, "tetra"), 400, "file", contains="file name")
    assert_error(upload(mesh_client, b"", "empty.obj"), 400, "file", contains="empty")
    assert_error(mesh_client.post("/api/meshes", files={"other": ("x.obj", TETRA_OBJ)}), 422, "file")
    assert_error(mesh_client.post("/api/meshes", data={"file": "not a file"}, files={"x": ("x", b"1")}), 422, "file")
    assert_error(mesh_client.post("/api/meshes", content=TETRA_OBJ), 400, contains="multipart")
    # a body cut short holds no file part
    assert_error(mesh_client.post("/api/meshes", content=b"--x\r\nbroken",
                                  headers={"content-type": "multipart/form-data; boundary=x"}), 422, "file")
    assert_error(mesh_client.post("/api/meshes", content=b"--x\r\nContent-Disposition: form-data\r\n\r\n1\r\n--x--",
                                  headers={"content-type": "multipart/form-data; boundary=x"}), 400)


def test_limits_on_file_size_and_triangles(mesh_client: TestClient) -> None:
    big = trimesh.creation.icosphere(subdivisions=5)  # 20480 triangles
    data = big.export(file_type="stl")
    assert isinstance(data, bytes) and len(data) < 256 * 1024 * 4
    too_many = trimesh.creation.icosphere(subdivisions=4).export(file_type="stl")  # 5120 triangles > 5000
    assert isinstance(too_many, bytes) and len(too_many) <= 256 * 1024  # but a file under the size limit
    assert_error(upload(mesh_client, too_many, "many.stl"), 400, contains="5000")
    assert_error(upload(mesh_client, data, "big.stl"), 413, contains="limit")
    oversized = b"v 0 0 0\n" * (300 * 1024 // 8)
    assert_error(upload(mesh_client, oversized, "big.obj"), 413)


def test_triangle_limit(make_client: Callable[..., TestClient]) -> None:
    client = make_client(max_upload_triangles=10)
    error = assert_error(upload(client, exported("obj"), "ball.obj"), 400)
    assert "80 triangles" in error["message"] and "10" in error["message"]


def test_uploads_survive_a_restart(make_client: Callable[..., TestClient]) -> None:
    first = make_client()
    ident = upload(first, TETRA_OBJ, "t.obj").json()["id"]
    first.__exit__(None, None, None)
    second = make_client()
    assert second.get(f"/api/meshes/{ident}").json()["triangle_count"] == 4
    assert json.loads(second.get(f"/api/meshes/{ident}").content)["id"] == ident



def test_every_upload_form_is_closed(mesh_client: TestClient, monkeypatch: pytest.MonkeyPatch) -> None:
    """The form's spooled files are closed when the request ends (answer or error), not left to the GC."""
    from starlette.datastructures import FormData

    closed: list[int] = []
    real_close = FormData.close

    async def counting_close(self: FormData) -> None:
        closed.append(1)
        await real_close(self)

    monkeypatch.setattr(FormData, "close", counting_close)
    assert upload(mesh_client, TETRA_OBJ, "tetra.obj").status_code in (200, 201)
    assert_error(upload(mesh_client, TETRA_OBJ, "tetra.xyz"), 400, "file")
    assert_error(mesh_client.post("/api/meshes", files={"other": ("x.obj", TETRA_OBJ)}), 422, "file")
    scene = json.dumps(small_scene())
    assert_error(mesh_client.post("/api/compare", data={"scene": scene},
                                  files={"image": ("a.png", b"not a png", "image/png")}), 400, "image")
    assert len(closed) == 4

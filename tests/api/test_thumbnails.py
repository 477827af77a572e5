"""What the page's gallery and instructor mode need of the service: presets' thumbnails (drawn by the
reference renderer, cached, keyed by the scene), `GET /api/instructor/check`, and a stale edit's 409
that says who wrote the current version and when, with that preset.

The tests that write take `database_url`: they run on SQLite and, with LIGHTLAB_TEST_POSTGRES_URL,
on PostgreSQL too.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient

from lightlab.api.routes.thumbnails import THUMBNAIL_BOX, thumbnail_size
from lightlab.compare import read_png
from support import small_scene

from .conftest import AUTH, assert_error

Client = Callable[..., TestClient]


def new_preset(slug: str = "thumb-spot", **fields: Any) -> dict[str, Any]:
    body: dict[str, Any] = {"slug": slug, "title": "A spot", "description": "A spot on a sphere.", "author": "Ada",
                            "tags": ["spot"], "scene": small_scene()}
    body.update(fields)
    return body


@pytest.fixture
def db_client(make_client: Client, database_url: str | None) -> TestClient:
    return make_client(database_url=database_url)


def png_size(data: bytes) -> tuple[int, int]:
    image = read_png(data)
    return image.shape[1], image.shape[0]


# --------------------------------------------------------------------------- thumbnails


@pytest.mark.parametrize(("size", "expected"), [
    ((512, 512), (144, 144)), ((768, 384), (192, 96)), ((64, 48), (192, 144)), ((4, 3), (192, 144)),
    ((1, 1000), (1, 144)), ((4096, 8), (192, 1)), ((1000, 1), (192, 1)),
])
def test_the_thumbnail_fits_the_box_keeping_the_aspect(size: tuple[int, int], expected: tuple[int, int]) -> None:
    assert thumbnail_size(*size) == expected
    width, height = thumbnail_size(*size)
    assert 1 <= width <= THUMBNAIL_BOX[0] and 1 <= height <= THUMBNAIL_BOX[1]


def test_the_thumbnail_keeps_within_the_servers_pixel_limit() -> None:
    assert thumbnail_size(512, 512, max_pixels=64 * 64) == (64, 64)
    width, height = thumbnail_size(768, 384, max_pixels=4096)
    assert width * height <= 4096 and abs(width / height - 2) < 0.05


def test_the_routes_are_documented(client: TestClient) -> None:
    paths = client.get("/openapi.json").json()["paths"]
    thumbnail = paths["/api/presets/{slug}/thumbnail"]["get"]
    assert {"200", "304", "404", "503"} <= set(thumbnail["responses"]) and thumbnail["summary"]
    assert "image/png" in thumbnail["responses"]["200"]["content"]
    check = paths["/api/instructor/check"]["get"]
    assert {"200", "401", "403"} <= set(check["responses"])
    for operation in (thumbnail, check):
        for status, response in operation["responses"].items():
            if status.startswith(("4", "5")):
                assert response["content"]["application/json"]["schema"] == {
                    "$ref": "#/components/schemas/ErrorResponse"}


def test_a_lessons_thumbnail_is_cached_and_revalidated(client: TestClient) -> None:
    lessons = [p for p in client.get("/api/presets").json()["data"] if p["source"] == "lesson"]
    slug = lessons[0]["slug"]
    viewport = client.get(f"/api/presets/{slug}").json()["scene"].get("viewport", {})
    first = client.get(f"/api/presets/{slug}/thumbnail")
    assert first.status_code == 200, first.text
    assert first.headers["content-type"] == "image/png"
    assert first.headers["cache-control"] == "no-cache"
    assert first.headers["x-lightlab-cache"] == "miss"
    assert png_size(first.content) == thumbnail_size(viewport.get("width", 512), viewport.get("height", 512))
    assert read_png(first.content).max() > 0, "something is drawn"
    etag = first.headers["etag"]
    again = client.get(f"/api/presets/{slug}/thumbnail")
    assert again.headers["x-lightlab-cache"] == "hit" and again.headers["etag"] == etag
    assert again.content == first.content
    unchanged = client.get(f"/api/presets/{slug}/thumbnail", headers={"If-None-Match": etag})
    assert unchanged.status_code == 304 and unchanged.headers["etag"] == etag and unchanged.content == b""


def test_a_gallery_asking_for_many_at_once_waits_rather_than_filling_the_pool(make_client: Client) -> None:
    # one worker and no queue: a second job in the pool at once would be refused (503)
    client = make_client(render_workers=1, render_queue=0)
    slugs = [p["slug"] for p in client.get("/api/presets").json()["data"]][:4]
    with ThreadPoolExecutor(max_workers=len(slugs)) as pool:
        answers = list(pool.map(lambda slug: client.get(f"/api/presets/{slug}/thumbnail"), slugs))
    assert [a.status_code for a in answers] == [200] * len(slugs), [a.text for a in answers]


def test_the_thumbnail_is_the_reference_render_at_its_size(db_client: TestClient) -> None:
    assert db_client.post("/api/presets", json=new_preset(), headers=AUTH).status_code == 201
    thumb = db_client.get("/api/presets/thumb-spot/thumbnail")
    assert thumb.status_code == 200, thumb.text
    assert png_size(thumb.content) == (192, 144)  # 64 x 48, scaled up to the box
    # the same scene at the same size through /api/render: the one render, from the cache
    render = db_client.post("/api/render", json=small_scene(viewport={"width": 192, "height": 144}))
    assert render.status_code == 200 and render.headers["x-lightlab-cache"] == "hit"
    assert render.headers["etag"] == thumb.headers["etag"]
    assert np.array_equal(read_png(render.content), read_png(thumb.content))


def test_an_edit_of_the_scene_gives_a_new_thumbnail(db_client: TestClient) -> None:
    db_client.post("/api/presets", json=new_preset(), headers=AUTH)
    first = db_client.get("/api/presets/thumb-spot/thumbnail")
    retitled = db_client.patch("/api/presets/thumb-spot", json={"version": 1, "title": "Renamed"}, headers=AUTH)
    assert retitled.status_code == 200, retitled.text
    same = db_client.get("/api/presets/thumb-spot/thumbnail", headers={"If-None-Match": first.headers["etag"]})
    assert same.status_code == 304, "a new title is the same picture"
    red = small_scene(clear_color=[1, 0, 0, 1])
    assert db_client.patch("/api/presets/thumb-spot", json={"version": 2, "scene": red},
                           headers=AUTH).status_code == 200
    changed = db_client.get("/api/presets/thumb-spot/thumbnail", headers={"If-None-Match": first.headers["etag"]})
    assert changed.status_code == 200 and changed.headers["etag"] != first.headers["etag"]
    assert tuple(read_png(changed.content)[0, 0]) == (255, 0, 0), "the corner shows the new clear color"


def test_no_thumbnail_without_a_preset(db_client: TestClient) -> None:
    assert_error(db_client.get("/api/presets/nobody-here/thumbnail"), 404, contains="nobody-here")
    assert_error(db_client.get("/api/presets/NOT%20a%20slug/thumbnail"), 404)
    db_client.post("/api/presets", json=new_preset(), headers=AUTH)
    assert db_client.delete("/api/presets/thumb-spot", headers=AUTH).status_code == 204
    assert_error(db_client.get("/api/presets/thumb-spot/thumbnail"), 404, contains="deleted")


# --------------------------------------------------------------------------- the instructor check


def test_the_instructor_check_takes_the_token_only(client: TestClient) -> None:
    assert_error(client.get("/api/instructor/check"), 401, contains="Authorization: Bearer")
    assert_error(client.get("/api/instructor/check", headers={"Authorization": "Bearer not-the-token"}), 403,
                 contains="wrong")
    ok = client.get("/api/instructor/check", headers=AUTH)
    assert ok.status_code == 200 and ok.json() == {"ok": True}


# --------------------------------------------------------------------------- a stale write's 409


def test_a_stale_edit_says_who_wrote_the_current_version(db_client: TestClient) -> None:
    db_client.post("/api/presets", json=new_preset(), headers=AUTH)
    theirs = db_client.patch("/api/presets/thumb-spot", json={"version": 1, "title": "Grace's spot", "author": "Grace"},
                             headers=AUTH).json()
    stale = db_client.patch("/api/presets/thumb-spot", json={"version": 1, "title": "Ada's spot", "author": "Ada"},
                            headers=AUTH)
    # the shape every client reads stays: status, message (naming the current version) and path
    error = assert_error(stale, 409, "version", contains="version 2")
    assert stale.headers["x-current-version"] == "2"
    assert "Grace" in error["message"] and theirs["updated"][:19] in error["message"]
    current = error["current"]
    assert current["version"] == 2 and current["author"] == "Grace" and current["updated"] == theirs["updated"]
    assert current["title"] == "Grace's spot" and current["scene"] == theirs["scene"]
    assert current == theirs, "the preset as GET answers it"
    assert db_client.get("/api/presets/thumb-spot").json()["title"] == "Grace's spot"  # nothing was written


def test_stale_rollbacks_and_deletions_carry_the_current_preset_too(db_client: TestClient) -> None:
    db_client.post("/api/presets", json=new_preset(), headers=AUTH)
    db_client.patch("/api/presets/thumb-spot", json={"version": 1, "title": "Two", "author": "Grace"}, headers=AUTH)
    rollback = db_client.post("/api/presets/thumb-spot/rollback", json={"to_version": 1, "version": 1}, headers=AUTH)
    assert assert_error(rollback, 409, "version")["current"]["author"] == "Grace"
    delete = db_client.delete("/api/presets/thumb-spot", params={"version": 1}, headers=AUTH)
    assert assert_error(delete, 409, "version")["current"]["version"] == 2
    # other errors keep the plain shape
    assert "current" not in assert_error(db_client.get("/api/presets/nobody-here"), 404)

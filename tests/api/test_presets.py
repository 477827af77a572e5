"""Presets: lessons and instructors' presets, the token, versions, rollback, deletion, concurrent edits.

The tests that write take `database_url`: they run on SQLite and, with LIGHTLAB_TEST_POSTGRES_URL,
on PostgreSQL too.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import pytest
from fastapi.testclient import TestClient

from lightlab.scene import parse_scene
from support import small_scene

from .conftest import AUTH, assert_error

Client = Callable[..., TestClient]


def new_preset(slug: str = "my-spotlight", **fields: Any) -> dict[str, Any]:
    body: dict[str, Any] = {"slug": slug, "title": "My spotlight", "description": "A spot on a floor.",
                            "author": "Ada", "tags": ["spot", "lights"],
                            "scene": small_scene(lights=[{"position": [0, 2, 0, 1], "spot_cutoff": 30,
                                                          "spot_direction": [0, -1, 0]}])}
    body.update(fields)
    return body


@pytest.fixture
def db_client(make_client: Client, database_url: str | None) -> TestClient:
    return make_client(database_url=database_url)


# --------------------------------------------------------------------------- lessons


def test_lessons_are_listed_with_their_source(client: TestClient) -> None:
    body = client.get("/api/presets").json()
    lessons = [p for p in body["data"] if p["source"] == "lesson"]
    assert len(lessons) >= 8
    assert body["count"] == len(body["data"])
    for lesson in lessons:
        assert lesson["title"] and len(lesson["description"]) > 100
        assert lesson["version"] == 1 and "scene" not in lesson
    full = client.get(f"/api/presets/{lessons[0]['slug']}").json()
    parse_scene(full["scene"])  # the scene is there, and valid


def test_lessons_are_read_only(client: TestClient) -> None:
    slug = client.get("/api/presets").json()["data"][0]["slug"]
    assert_error(client.patch(f"/api/presets/{slug}", json={"version": 1, "title": "x"}, headers=AUTH), 403,
                 contains="read-only")
    assert_error(client.delete(f"/api/presets/{slug}", headers=AUTH), 403)
    assert_error(client.post("/api/presets", json=new_preset(slug), headers=AUTH), 403, "slug")
    assert_error(client.get(f"/api/presets/{slug}/versions"), 404, contains="lesson")


# --------------------------------------------------------------------------- the token


def test_writes_need_the_token(client: TestClient) -> None:
    response = client.post("/api/presets", json=new_preset())
    assert_error(response, 401, contains="Bearer")
    assert response.headers["www-authenticate"].startswith("Bearer")
    assert_error(client.post("/api/presets", json=new_preset(), headers={"Authorization": "Bearer wrong"}), 403,
                 contains="wrong")
    assert_error(client.post("/api/presets", json=new_preset(), headers={"Authorization": "Basic YTpi"}), 401)
    assert_error(client.post("/api/presets", json=new_preset(), headers={"Authorization": "Bearer"}), 401)
    latin1 = {"Authorization": "Bearer tëst".encode("latin-1")}
    assert_error(client.post("/api/presets", json=new_preset(), headers=latin1), 403)
    # a write without the token says nothing about its body
    assert_error(client.post("/api/presets", json={"slug": "Not A Slug"}), 401)
    assert client.get("/api/presets").status_code == 200  # reads are open


def test_every_write_checks_the_token(db_client: TestClient) -> None:
    db_client.post("/api/presets", json=new_preset(), headers=AUTH)
    wrong = {"Authorization": "Bearer not-the-token-at-all"}
    for method, url, body in (("PATCH", "/api/presets/my-spotlight", {"version": 1, "title": "x"}),
                              ("POST", "/api/presets/my-spotlight/rollback", {"version": 1, "to_version": 1}),
                              ("DELETE", "/api/presets/my-spotlight", None)):
        assert_error(db_client.request(method, url, json=body), 401)
        assert_error(db_client.request(method, url, json=body, headers=wrong), 403)
    assert db_client.get("/api/presets/my-spotlight").json()["version"] == 1


# --------------------------------------------------------------------------- create, read, edit


def test_create_and_read(db_client: TestClient) -> None:
    response = db_client.post("/api/presets", json=new_preset(), headers=AUTH)
    assert response.status_code == 201, response.text
    assert response.headers["location"] == "/api/presets/my-spotlight"
    created = response.json()
    assert created["version"] == 1 and created["source"] == "instructor"
    assert created["created"] == created["updated"]
    assert created["scene"] == new_preset()["scene"]  # kept as written, key order too
    assert list(created["scene"]) == list(new_preset()["scene"])
    got = db_client.get("/api/presets/my-spotlight").json()
    assert got == created
    listed = [p for p in db_client.get("/api/presets").json()["data"] if p["slug"] == "my-spotlight"]
    assert listed and listed[0]["source"] == "instructor" and "scene" not in listed[0]
    assert set(got) == {"slug", "title", "description", "author", "tags", "created", "updated", "version",
                        "source", "scene", "course", "things_to_try", "fix"}
    # an instructor's preset is on no course path and is no classic mistake
    assert got["course"] is None and got["things_to_try"] == [] and got["fix"] is None


def test_create_errors(db_client: TestClient) -> None:
    assert db_client.post("/api/presets", json=new_preset(), headers=AUTH).status_code == 201
    assert_error(db_client.post("/api/presets", json=new_preset(), headers=AUTH), 409, "slug")
    for slug in ("Has-Capitals", "under_score", "-leading", "trailing-", "double--hyphen", "", "x" * 65, "ünï"):
        assert_error(db_client.post("/api/presets", json=new_preset(slug), headers=AUTH), 422, "slug")
    bad_scene = new_preset("bad-scene", scene=small_scene(lights=[{"spot_exponent": 129}]))
    error = assert_error(db_client.post("/api/presets", json=bad_scene, headers=AUTH), 422,
                         "scene.lights[0].spot_exponent")
    assert error["message"] == "scene.lights[0].spot_exponent: must be in [0, 128] (got 129)"
    missing_asset = new_preset("no-asset", scene=small_scene(objects=[{"mesh": {"asset": "dragon"}}]))
    assert_error(db_client.post("/api/presets", json=missing_asset, headers=AUTH), 422, "scene.objects[0].mesh.asset")
    assert_error(db_client.post("/api/presets", json=new_preset("x", title=""), headers=AUTH), 422, "title")
    assert_error(db_client.post("/api/presets", json=new_preset("x", tags=["a", "a"]), headers=AUTH), 422, "tags")
    assert_error(db_client.post("/api/presets", json=new_preset("x", tags=["Not a tag"]), headers=AUTH), 422,
                 "tags[0]")
    assert_error(db_client.post("/api/presets", json=new_preset("x", extra=1), headers=AUTH), 422, "extra")
    assert_error(db_client.post("/api/presets", json={"title": "no slug", "scene": small_scene()}, headers=AUTH),
                 422, "slug")
    assert_error(db_client.post("/api/presets", json=new_preset("x", scene=[1]), headers=AUTH), 422, "scene")
    response = db_client.post("/api/presets", content=b'{"slug": "x", "title":',
                              headers={**AUTH, "content-type": "application/json"})
    assert_error(response, 400, contains="JSON")


def test_a_nul_character_in_a_text_field_is_refused(db_client: TestClient) -> None:
    # PostgreSQL's text columns cannot hold NUL: it used to be a 500 there.
    for field in ("title", "description", "author"):
        error = assert_error(db_client.post("/api/presets", json=new_preset("nul", **{field: "a\x00b"}),
                                            headers=AUTH), 422, field)
        assert "NUL" in error["message"]
    assert db_client.post("/api/presets", json=new_preset("nul"), headers=AUTH).status_code == 201
    for field in ("title", "description", "author"):
        edit = db_client.patch("/api/presets/nul", json={"version": 1, field: "\x00"}, headers=AUTH)
        assert_error(edit, 422, field, contains="NUL")
    assert db_client.get("/api/presets/nul").json()["version"] == 1


def test_a_nul_character_in_a_scene_string_round_trips(db_client: TestClient) -> None:
    # Scenes are stored as JSON text (`json`, not `jsonb`, on PostgreSQL): an escaped NUL is kept as given.
    scene = small_scene(title="t\x00", description="d\x00")
    scene["objects"][0]["name"] = "o\x00"
    created = db_client.post("/api/presets", json=new_preset("nul-scene", scene=scene), headers=AUTH)
    assert created.status_code == 201, created.text
    assert db_client.get("/api/presets/nul-scene").json()["scene"] == scene
    assert db_client.get("/api/presets/nul-scene/versions/1").json()["scene"] == scene


def test_edit_needs_the_current_version(db_client: TestClient) -> None:
    db_client.post("/api/presets", json=new_preset(), headers=AUTH)
    edited = db_client.patch("/api/presets/my-spotlight", json={"version": 1, "title": "Sharper"}, headers=AUTH)
    assert edited.status_code == 200, edited.text
    body = edited.json()
    assert body["version"] == 2 and body["title"] == "Sharper" and body["author"] == "Ada"  # the rest is kept
    assert body["updated"] >= body["created"]
    stale = db_client.patch("/api/presets/my-spotlight", json={"version": 1, "title": "Lost?"}, headers=AUTH)
    assert_error(stale, 409, "version", contains="version 2")
    assert stale.headers["x-current-version"] == "2"
    assert db_client.get("/api/presets/my-spotlight").json()["title"] == "Sharper"
    new_scene = small_scene(clear_color=[0.1, 0.1, 0.1, 1])
    again = db_client.patch("/api/presets/my-spotlight", json={"version": 2, "scene": new_scene}, headers=AUTH)
    assert again.json()["scene"] == new_scene and again.json()["version"] == 3


def test_edit_errors(db_client: TestClient) -> None:
    db_client.post("/api/presets", json=new_preset(), headers=AUTH)
    assert_error(db_client.patch("/api/presets/nobody", json={"version": 1, "title": "x"}, headers=AUTH), 404)
    assert_error(db_client.patch("/api/presets/my-spotlight", json={"title": "x"}, headers=AUTH), 422, "version")
    assert_error(db_client.patch("/api/presets/my-spotlight", json={"version": 0}, headers=AUTH), 422, "version")
    assert_error(db_client.patch("/api/presets/my-spotlight", json={"version": 1}, headers=AUTH), 422,
                 contains="nothing to change")
    bad = {"version": 1, "scene": small_scene(camera={"eye": [0, 0, 0], "center": [0, 0, 0]})}
    assert_error(db_client.patch("/api/presets/my-spotlight", json=bad, headers=AUTH), 422, "scene.camera.center")
    assert db_client.get("/api/presets/my-spotlight").json()["version"] == 1  # nothing was written


def test_unknown_preset_is_404(client: TestClient) -> None:
    assert_error(client.get("/api/presets/nobody-here"), 404, contains="nobody-here")
    assert_error(client.get("/api/presets/NOT%20a%20slug"), 404)
    assert_error(client.get("/api/presets/nobody-here/versions"), 404)
    assert_error(client.get("/api/presets/nobody-here/versions/1"), 404)


# --------------------------------------------------------------------------- history, rollback, deletion


def test_history_and_rollback(db_client: TestClient) -> None:
    original = db_client.post("/api/presets", json=new_preset(), headers=AUTH).json()
    db_client.patch("/api/presets/my-spotlight", json={"version": 1, "title": "Two"}, headers=AUTH)
    db_client.patch("/api/presets/my-spotlight", json={"version": 2, "title": "Three", "tags": []}, headers=AUTH)
    history = db_client.get("/api/presets/my-spotlight/versions").json()
    assert history["current_version"] == 3 and history["count"] == 3
    assert [(v["version"], v["action"], v["title"]) for v in history["data"]] == [
        (3, "update", "Three"), (2, "update", "Two"), (1, "create", "My spotlight")]
    first = db_client.get("/api/presets/my-spotlight/versions/1").json()
    assert first["scene"] == original["scene"] and first["tags"] == ["spot", "lights"]
    assert_error(db_client.get("/api/presets/my-spotlight/versions/9"), 404, contains="1..3")

    rolled = db_client.post("/api/presets/my-spotlight/rollback", json={"to_version": 1, "version": 3},
                            headers=AUTH)
    assert rolled.status_code == 200, rolled.text
    body = rolled.json()
    assert body["version"] == 4 and body["title"] == "My spotlight" and body["tags"] == ["spot", "lights"]
    latest = db_client.get("/api/presets/my-spotlight/versions").json()["data"][0]
    assert latest["action"] == "rollback" and latest["rolled_back_to"] == 1
    assert_error(db_client.post("/api/presets/my-spotlight/rollback", json={"to_version": 2, "version": 3},
                                headers=AUTH), 409, "version")
    assert_error(db_client.post("/api/presets/my-spotlight/rollback", json={"to_version": 7, "version": 4},
                                headers=AUTH), 404, "to_version")
    assert db_client.get("/api/presets/my-spotlight").json()["version"] == 4


def test_delete_keeps_the_history_and_rollback_restores(db_client: TestClient) -> None:
    db_client.post("/api/presets", json=new_preset(), headers=AUTH)
    db_client.patch("/api/presets/my-spotlight", json={"version": 1, "title": "Two"}, headers=AUTH)
    assert_error(db_client.delete("/api/presets/my-spotlight", params={"version": 1}, headers=AUTH), 409)
    assert db_client.delete("/api/presets/my-spotlight", params={"version": 2}, headers=AUTH).status_code == 204
    assert_error(db_client.get("/api/presets/my-spotlight"), 404, contains="deleted")
    assert "my-spotlight" not in [p["slug"] for p in db_client.get("/api/presets").json()["data"]]
    assert_error(db_client.patch("/api/presets/my-spotlight", json={"version": 3, "title": "x"}, headers=AUTH), 404)
    assert_error(db_client.delete("/api/presets/my-spotlight", headers=AUTH), 404)
    history = db_client.get("/api/presets/my-spotlight/versions").json()
    assert history["deleted"] is not None and history["data"][0]["action"] == "delete"
    restored = db_client.post("/api/presets/my-spotlight/rollback", json={"to_version": 2, "version": 3},
                              headers=AUTH)
    assert restored.status_code == 200 and restored.json()["title"] == "Two" and restored.json()["version"] == 4
    assert db_client.get("/api/presets/my-spotlight").status_code == 200


def test_a_deleted_slug_can_be_created_again_keeping_its_history(db_client: TestClient) -> None:
    db_client.post("/api/presets", json=new_preset(), headers=AUTH)
    db_client.delete("/api/presets/my-spotlight", headers=AUTH)
    again = db_client.post("/api/presets", json=new_preset(title="Fresh"), headers=AUTH)
    assert again.status_code == 201, again.text
    assert again.json()["version"] == 3 and again.json()["title"] == "Fresh"
    actions = [v["action"] for v in db_client.get("/api/presets/my-spotlight/versions").json()["data"]]
    assert actions == ["create", "delete", "create"]


def test_a_failed_write_leaves_the_last_good_version(db_client: TestClient, monkeypatch: pytest.MonkeyPatch) -> None:
    """The history row is written in the same transaction: a failure after the UPDATE undoes it."""
    from lightlab.db import crud

    db_client.post("/api/presets", json=new_preset(), headers=AUTH)

    def crash(*args: object, **kwargs: object) -> None:
        raise RuntimeError("the process died here")

    monkeypatch.setattr(crud, "_record", crash)
    response = db_client.patch("/api/presets/my-spotlight", json={"version": 1, "title": "Half written"},
                               headers=AUTH)
    assert_error(response, 500, contains="incident")
    monkeypatch.undo()
    current = db_client.get("/api/presets/my-spotlight").json()
    assert current["version"] == 1 and current["title"] == "My spotlight"
    assert db_client.get("/api/presets/my-spotlight/versions").json()["count"] == 1
    edited = db_client.patch("/api/presets/my-spotlight", json={"version": 1, "title": "Whole"}, headers=AUTH)
    assert edited.json()["version"] == 2


# --------------------------------------------------------------------------- concurrency and restarts


def test_concurrent_edits_lose_nothing(db_client: TestClient) -> None:
    """Threads doing read-modify-write, retrying on 409: every edit lands as its own version."""
    db_client.post("/api/presets", json=new_preset(description=""), headers=AUTH)
    writers, edits_each = 6, 5
    conflicts = [0] * writers
    failures: list[str] = []

    def writer(w: int) -> None:
        for e in range(edits_each):
            for _ in range(200):
                current = db_client.get("/api/presets/my-spotlight").json()
                description = f"{current['description']} w{w}-e{e}"
                response = db_client.patch("/api/presets/my-spotlight", headers=AUTH,
                                           json={"version": current["version"], "description": description})
                if response.status_code == 200:
                    break
                if response.status_code != 409:
                    failures.append(response.text)
                    return
                conflicts[w] += 1
            else:
                failures.append(f"writer {w} gave up on edit {e}")

    threads = [threading.Thread(target=writer, args=(w,)) for w in range(writers)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not failures
    final = db_client.get("/api/presets/my-spotlight").json()
    assert final["version"] == 1 + writers * edits_each
    # every edit read the one before it, so the description holds all of them
    assert sorted(final["description"].split()) == sorted(f"w{w}-e{e}" for w in range(writers)
                                                          for e in range(edits_each))
    history = db_client.get("/api/presets/my-spotlight/versions").json()
    assert history["count"] == final["version"]
    assert [v["version"] for v in history["data"]] == list(range(final["version"], 0, -1))
    assert sum(conflicts) > 0  # the test did race


def test_presets_survive_a_restart(make_client: Client, database_url: str | None) -> None:
    first = make_client(database_url=database_url)
    first.post("/api/presets", json=new_preset(), headers=AUTH)
    first.patch("/api/presets/my-spotlight", json={"version": 1, "title": "Before the restart"}, headers=AUTH)
    before = first.get("/api/presets/my-spotlight").json()
    first.__exit__(None, None, None)

    second = make_client(database_url=database_url)  # the same data folder and database
    assert second.get("/api/presets/my-spotlight").json() == before
    assert second.get("/api/presets/my-spotlight/versions").json()["count"] == 2
    edited = second.patch("/api/presets/my-spotlight", json={"version": 2, "title": "After"}, headers=AUTH)
    assert edited.json()["version"] == 3
    health = second.get("/api/health").json()
    assert health["database"] == ("sqlite" if database_url is None else "postgresql")
    assert health["database_revision"] == "0004_meshes"

"""Exercises: writes with the token, the student's view, versions, the check (verdict, locked paths, tolerance,
feedback), the target image and the attempts as JSON and CSV.

The tests that write take `database_url`: they run on SQLite and, with LIGHTLAB_TEST_POSTGRES_URL, on
PostgreSQL too. The images a student "sends" are made by the reference renderer.
"""

from __future__ import annotations

import copy
import csv
import io
import json
import threading
from collections.abc import Callable
from typing import Any

import httpx
import numpy as np
import pytest
from alembic import command
from fastapi.testclient import TestClient
from sqlalchemy import insert, select

from lightlab.api.routes.exercises import csv_cell, student_name
from lightlab.compare import compare_maps, png_bytes, read_png
from lightlab.db import crud
from lightlab.db.models import Exercise, ExerciseVersion
from lightlab.db.session import alembic_config, make_engine, session_factory, upgrade
from lightlab.exercises import Tolerance, UnlockedPathError, check_unlocked, filled, first_locked_change
from lightlab.renderers import render_image
from lightlab.scene import parse_scene
from support import small_scene

from .conftest import AUTH, assert_error

Client = Callable[..., TestClient]

START = small_scene(title="warm it up")
TARGET = small_scene(title="warm it up", lights=[{"position": [1, 2, 3, 0], "diffuse": [1, 0.45, 0.1, 1]}])
UNLOCKED = ["lights.0.diffuse", "objects.0.material.shininess"]
WRONG = {"Authorization": "Bearer not-the-token-at-all"}
HEAD = "0004_meshes"  # the newest migration
PUBLIC_FIELDS = {"slug", "title", "description", "version", "start_scene", "unlocked", "hints", "tolerance",
                 "target_image"}


def new_exercise(slug: str = "warm-light", **fields: Any) -> dict[str, Any]:
    body: dict[str, Any] = {"slug": slug, "title": "A warm light", "description": "Make the sphere orange.",
                            "author": "Ada", "start_scene": START, "target_scene": TARGET, "unlocked": UNLOCKED,
                            "hints": {"lights.0.diffuse": "GL_DIFFUSE of GL_LIGHT0: less blue, more red"}}
    body.update(fields)
    return body


def drawn(scene: dict[str, Any]) -> bytes:
    """The PNG the reference renderer makes of `scene`: a student's image that is exactly right for it."""
    return png_bytes(render_image(parse_scene(scene), "reference"))


def check(client: TestClient, slug: str, scene: dict[str, Any], image: bytes, name: str = "Grace") -> httpx.Response:
    response: httpx.Response = client.post(f"/api/exercises/{slug}/check",
                                           data={"scene": json.dumps(scene), "name": name},
                                           files={"image": ("snapshot.png", image, "image/png")})
    return response


@pytest.fixture
def db_client(make_client: Client, database_url: str | None) -> TestClient:
    return make_client(database_url=database_url)


@pytest.fixture(scope="module")
def target_png() -> bytes:
    return drawn(TARGET)


# --------------------------------------------------------------------------- the pure helpers


def test_unlocked_paths_must_be_in_the_filled_start_scene() -> None:
    start = filled(parse_scene(START))
    # values left out of the written scene are there once filled, a null one (color_material) too
    check_unlocked(["lights.0.spot_cutoff", "objects.0.material.shininess", "color_material", "camera",
                    "lights.0.position.3", "objects.0"], start)
    for path, words in (("lights.1.diffuse", "lights has 1 item (0..0)"),
                        ("objects.0.material.shine", "objects.0.material has no 'shine' (it has ambient, diffuse"),
                        ("objects.0.material.back.diffuse", "objects.0.material.back is null"),
                        ("lights.0.diffuse.4", "lights.0.diffuse has 4 items (0..3)"),
                        ("lights.0.diffuse.0.x", "lights.0.diffuse.0 is a number"),
                        ("lights.x", "lights is a list: the next part must be an index (0..0)"),
                        ("lamps", "the scene has no 'lamps'")):
        with pytest.raises(UnlockedPathError) as error:
            check_unlocked(["lights.0.diffuse", path], start)
        assert error.value.index == 1 and error.value.path == path
        assert error.value.message.startswith(f"{path} is not in the start scene: "), error.value.message
        assert words in error.value.message, error.value.message


def test_the_first_locked_change_is_named() -> None:
    start = filled(parse_scene(START))

    def changed(**fields: Any) -> dict[str, Any]:
        return filled(parse_scene(small_scene(title="warm it up", **fields)))

    assert first_locked_change(start, start, UNLOCKED) is None
    warm = changed(lights=[{"position": [1, 2, 3, 0], "diffuse": [1, 0.5, 0, 1]}])
    assert first_locked_change(start, warm, UNLOCKED) is None  # an unlocked path
    assert first_locked_change(start, warm, ["lights.0"]) is None  # under an unlocked path
    moved = changed(lights=[{"position": [1, 2, 4, 0]}])
    locked = first_locked_change(start, moved, UNLOCKED)
    assert locked is not None and locked.path == "lights.0.position"  # the vector, as the page edits it
    assert locked.message(UNLOCKED) == ("lights.0.position is locked in this exercise (unlocked: lights.0.diffuse, "
                                        "objects.0.material.shininess): the start scene has [1.0, 2.0, 3.0, 0.0], "
                                        "this scene [1.0, 2.0, 4.0, 0.0]")
    # one item of a vector unlocked: the others stay locked, each
    assert first_locked_change(start, changed(lights=[{"position": [1, 2, 3, 1]}]), ["lights.0.position.3"]) is None
    item = first_locked_change(start, moved, ["lights.0.position.3"])
    assert item is not None and item.path == "lights.0.position.2"
    two = changed(lights=[{"position": [1, 2, 3, 0]}, {"position": [0, 1, 0, 0]}])
    more = first_locked_change(start, two, ["lights.0"])
    assert more is not None and more.path == "lights" and "1 items here, this scene 2" in more.detail
    orbit = first_locked_change(start, changed(camera={"eye": [0, 1, 5]}), UNLOCKED)
    assert orbit is not None and orbit.path == "camera.eye"
    assert first_locked_change(start, changed(camera={"eye": [0, 1, 5]}), ["camera"]) is None
    ortho = first_locked_change(start, changed(camera={"projection": "ortho"}), ["lights"])
    assert ortho is not None and ortho.path.startswith("camera.")
    flat = first_locked_change(start, changed(shade_model="flat"), UNLOCKED)
    assert flat is not None and flat.path == "shade_model" and '"smooth"' in flat.detail
    # a float32 round trip of a locked value is no change; a visible difference is
    nudged = copy.deepcopy(start)
    nudged["objects"][0]["material"]["diffuse"] = [float(np.float32(v)) for v in start["objects"][0]["material"]
                                                   ["diffuse"]]
    assert nudged != start and first_locked_change(start, nudged, UNLOCKED) is None
    nudged["objects"][0]["material"]["diffuse"][0] += 1e-3
    assert first_locked_change(start, nudged, UNLOCKED) is not None


def test_the_tolerance_model() -> None:
    assert Tolerance.of(None) == Tolerance(3, 0.999) and Tolerance.of(None).strict
    loose = Tolerance.of({"max_channel_diff": 8, "min_matching": 0.95})
    assert not loose.strict and "95% of the pixels within 8/255" in loose.describe()
    for bad in ({"max_channel_diff": 2}, {"max_channel_diff": 65}, {"min_matching": 0.8}, {"min_matching": 1.0}):
        with pytest.raises(ValueError, match="must be"):
            Tolerance.of(bad)


def test_compare_takes_a_looser_tolerance_and_keeps_its_default() -> None:
    image = read_png(drawn(TARGET))
    brighter = np.clip(image.astype(np.int16) + 6, 0, 255).astype(np.uint8)
    assert not compare_maps(image, brighter)[0].agree
    assert not compare_maps(image, brighter, tolerance=5)[0].agree
    assert compare_maps(image, brighter, tolerance=6)[0].agree
    # min_matching: a stripe of wrong pixels with no triangle under them (background) is an edge of sorts
    coverage = np.full(image.shape[:2], -1, dtype=np.int64)
    striped = image.copy()
    striped[:, :2] = 255 - striped[:, :2]
    share = compare_maps(image, striped, coverage)[0].matching_fraction
    assert share < 0.97
    assert not compare_maps(image, striped, coverage, min_matching=0.999)[0].agree
    assert compare_maps(image, striped, coverage, min_matching=share)[0].agree


def test_student_names_and_csv_cells() -> None:
    assert student_name("  Ada   Lovelace \n") == "Ada Lovelace"
    assert student_name("x" * 80) == "x" * 80
    for bad in (None, "", "   ", "x" * 81, "a\x00b", "bell\x07", "Ada\u200b", "\u202eadA", "Ada\ufeff"):
        with pytest.raises(Exception) as error:
            student_name(bad)
        assert getattr(error.value, "path", None) == "name"
    # lookalike spellings are one name; a Persian name keeps its zero-width non-joiner
    assert student_name("\uff21da") == "Ada"
    assert student_name("\u0645\u06cc\u200c\u0631\u0648\u062f") == "\u0645\u06cc\u200c\u0631\u0648\u062f"
    assert [csv_cell(v) for v in ("=SUM(A1)", "+1", "-1", "@x", "\tx", "plain", True, 3)] == [
        "'=SUM(A1)", "'+1", "'-1", "'@x", "'\tx", "plain", "true", "3"]


# --------------------------------------------------------------------------- the token


def test_instructor_routes_need_the_token(db_client: TestClient) -> None:
    assert_error(db_client.post("/api/exercises", json=new_exercise()), 401, contains="Bearer")
    assert_error(db_client.post("/api/exercises", json=new_exercise(), headers=WRONG), 403, contains="wrong")
    assert db_client.post("/api/exercises", json=new_exercise(), headers=AUTH).status_code == 201
    for method, url, body in (("GET", "/api/exercises", None),
                              ("GET", "/api/exercises/warm-light?full=1", None),
                              ("PATCH", "/api/exercises/warm-light", {"version": 1, "title": "x"}),
                              ("DELETE", "/api/exercises/warm-light", None),
                              ("GET", "/api/exercises/warm-light/attempts", None),
                              ("GET", "/api/exercises/warm-light/attempts?format=csv", None),
                              ("GET", "/api/exercises/warm-light/versions", None),
                              ("GET", "/api/exercises/warm-light/versions/1", None),
                              ("POST", "/api/exercises/warm-light/rollback", {"to_version": 1, "version": 1})):
        assert_error(db_client.request(method, url, json=body), 401)
        assert_error(db_client.request(method, url, json=body, headers=WRONG), 403)
    assert db_client.get("/api/exercises/warm-light").json()["version"] == 1  # a student's read is open


# --------------------------------------------------------------------------- create, read, edit, delete


def test_create_and_read(db_client: TestClient) -> None:
    response = db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    assert response.status_code == 201, response.text
    assert response.headers["location"] == "/api/exercises/warm-light"
    full = response.json()
    assert set(full) == PUBLIC_FIELDS | {"target_scene", "author", "created", "updated"}
    assert full["version"] == 1 and full["author"] == "Ada" and full["created"] == full["updated"]
    assert full["start_scene"] == START and full["target_scene"] == TARGET  # kept as written
    assert full["unlocked"] == UNLOCKED and full["tolerance"] is None
    assert full["target_image"] == "/api/exercises/warm-light/target.png?v=1"

    student = db_client.get("/api/exercises/warm-light").json()
    assert set(student) == PUBLIC_FIELDS  # no target scene, no author, no times
    assert student == {k: full[k] for k in PUBLIC_FIELDS}
    assert db_client.get("/api/exercises/warm-light", headers=AUTH).json() == student  # full only when asked
    assert db_client.get("/api/exercises/warm-light?full=1", headers=AUTH).json() == full

    listed = db_client.get("/api/exercises", headers=AUTH).json()
    assert listed["count"] == 1 and listed["data"][0]["slug"] == "warm-light"
    assert listed["data"][0]["attempts"] == 0 and "start_scene" not in listed["data"][0]


def test_create_errors(db_client: TestClient) -> None:
    def refused(status: int, path: str | None, contains: str | None = None, **fields: Any) -> None:
        body = {**new_exercise("e"), **fields}
        assert_error(db_client.post("/api/exercises", json=body, headers=AUTH), status, path, contains)

    assert db_client.post("/api/exercises", json=new_exercise(), headers=AUTH).status_code == 201
    assert_error(db_client.post("/api/exercises", json=new_exercise(), headers=AUTH), 409, "slug")
    refused(422, "slug", slug="Not A Slug")
    refused(422, "title", title="")
    refused(422, "start_scene.lights[0].spot_exponent", "must be in [0, 128]",
            start_scene=small_scene(lights=[{"spot_exponent": 129}]))
    refused(422, "target_scene.objects[0].mesh.asset", target_scene=small_scene(objects=[{"mesh": {"asset": "nope"}}]))
    refused(422, "target_scene.viewport", "the start scene's is 64x48",
            target_scene=small_scene(viewport={"width": 32, "height": 48}))
    refused(422, "unlocked[1]", "lights.1.diffuse is not in the start scene: lights has 1 item (0..0)",
            unlocked=["lights.0.diffuse", "lights.1.diffuse"])
    refused(422, "unlocked[0]", "it has ambient, diffuse, specular, emission, shininess, back",
            unlocked=["objects.0.material.shine"])
    refused(422, "unlocked", "path 'camera' is listed twice (item 1)", unlocked=["camera", "camera"])
    refused(422, "unlocked", unlocked=[])
    refused(422, "unlocked[0]", unlocked=["Lights.0"])
    refused(422, "hints.camera", "is a hint for a locked path", hints={"camera": "orbit"})
    refused(422, "hints.lights.0.diffuse", hints={"lights.0.diffuse": ""})
    refused(422, "tolerance.max_channel_diff", tolerance={"max_channel_diff": 2})
    refused(422, "tolerance.min_matching", tolerance={"max_channel_diff": 8, "min_matching": 0.5})
    refused(422, "extra", extra=1)
    # a target that differs where the student may not go could never be matched
    refused(422, "target_scene.camera.eye", "no student could match the target: unlock it",
            target_scene={**TARGET, "camera": {"eye": [0, 0, 6]}})
    assert db_client.get("/api/exercises", headers=AUTH).json()["count"] == 1  # nothing else was written
    # a hint for a path under an unlocked one is fine, as is a path only the filled scene has
    ok = new_exercise("hinted", unlocked=["lights.0", "lights.0.spot_cutoff"],
                      hints={"lights.0.diffuse": "warmer"}, tolerance={"max_channel_diff": 8})
    created = db_client.post("/api/exercises", json=ok, headers=AUTH)
    assert created.status_code == 201, created.text
    assert created.json()["tolerance"] == {"max_channel_diff": 8, "min_matching": 0.999}


def test_edit_needs_the_current_version(db_client: TestClient) -> None:
    db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    edited = db_client.patch("/api/exercises/warm-light", headers=AUTH,
                             json={"version": 1, "title": "Warmer", "author": "Edsger",
                                   "tolerance": {"max_channel_diff": 6, "min_matching": 0.99}})
    assert edited.status_code == 200, edited.text
    body = edited.json()
    assert body["version"] == 2 and body["title"] == "Warmer" and body["unlocked"] == UNLOCKED  # the rest is kept
    assert body["tolerance"] == {"max_channel_diff": 6, "min_matching": 0.99}
    assert body["target_image"].endswith("?v=2")

    stale = db_client.patch("/api/exercises/warm-light", json={"version": 1, "title": "Lost?"}, headers=AUTH)
    error = assert_error(stale, 409, "version", contains="version 2")
    assert "written by Edsger at " in error["message"]
    assert stale.headers["x-current-version"] == "2"
    assert error["current"]["version"] == 2 and error["current"]["title"] == "Warmer"
    assert db_client.get("/api/exercises/warm-light").json()["title"] == "Warmer"

    back = db_client.patch("/api/exercises/warm-light", json={"version": 2, "tolerance": None}, headers=AUTH)
    assert back.json()["tolerance"] is None and back.json()["version"] == 3
    assert_error(db_client.patch("/api/exercises/warm-light", json={"version": 3}, headers=AUTH), 422,
                 contains="nothing to change")
    assert_error(db_client.patch("/api/exercises/warm-light", json={"version": 3, "unlocked": ["lights.2"]},
                                 headers=AUTH), 422, "unlocked[0]")
    # the edit is checked whole: dropping the unlocked path a hint is for is refused
    assert_error(db_client.patch("/api/exercises/warm-light", json={"version": 3, "unlocked": ["camera"]},
                                 headers=AUTH), 422, "hints.lights.0.diffuse")
    assert_error(db_client.patch("/api/exercises/nobody", json={"version": 1, "title": "x"}, headers=AUTH), 404)
    assert db_client.get("/api/exercises/warm-light").json()["version"] == 3  # the refused edits wrote nothing
    state = db_client.app.state.lightlab  # type: ignore[attr-defined]
    with state.sessions() as session:
        rows = session.scalars(select(ExerciseVersion).where(ExerciseVersion.slug == "warm-light")
                               .order_by(ExerciseVersion.version)).all()
        assert [(r.version, r.action, r.title) for r in rows] == [
            (1, "create", "A warm light"), (2, "update", "Warmer"), (3, "update", "Warmer")]
        assert rows[1].tolerance == {"max_channel_diff": 6, "min_matching": 0.99} and rows[2].tolerance is None


def test_concurrent_edits_lose_nothing(db_client: TestClient) -> None:
    """Threads doing read-modify-write, retrying on 409: every edit lands as its own version."""
    db_client.post("/api/exercises", json=new_exercise(description=""), headers=AUTH)
    writers, edits_each = 4, 3
    failures: list[str] = []

    def writer(w: int) -> None:
        for e in range(edits_each):
            for _ in range(100):
                current = db_client.get("/api/exercises/warm-light?full=1", headers=AUTH).json()
                response = db_client.patch("/api/exercises/warm-light", headers=AUTH, json={
                    "version": current["version"], "description": f"{current['description']} w{w}-e{e}"})
                if response.status_code == 200:
                    break
                if response.status_code != 409:
                    failures.append(response.text)
                    return
            else:
                failures.append(f"writer {w} gave up on edit {e}")

    threads = [threading.Thread(target=writer, args=(w,)) for w in range(writers)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not failures
    final = db_client.get("/api/exercises/warm-light?full=1", headers=AUTH).json()
    assert final["version"] == 1 + writers * edits_each
    assert sorted(final["description"].split()) == sorted(f"w{w}-e{e}" for w in range(writers)
                                                          for e in range(edits_each))


def test_delete_keeps_the_attempts(db_client: TestClient, target_png: bytes) -> None:
    db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    assert check(db_client, "warm-light", TARGET, target_png).status_code == 200
    assert_error(db_client.delete("/api/exercises/warm-light", params={"version": 2}, headers=AUTH), 409, "version")
    assert db_client.delete("/api/exercises/warm-light", params={"version": 1}, headers=AUTH).status_code == 204
    assert_error(db_client.get("/api/exercises/warm-light"), 404, contains="deleted")
    assert_error(db_client.get("/api/exercises/warm-light/target.png"), 404)
    assert_error(check(db_client, "warm-light", TARGET, target_png), 404)
    assert_error(db_client.delete("/api/exercises/warm-light", headers=AUTH), 404)
    assert db_client.get("/api/exercises", headers=AUTH).json()["count"] == 0
    assert db_client.get("/api/exercises/warm-light/attempts", headers=AUTH).json()["count"] == 1
    again = db_client.post("/api/exercises", json=new_exercise(title="Again"), headers=AUTH)
    assert again.status_code == 201 and again.json()["version"] == 3
    assert_error(db_client.get("/api/exercises/nobody-here"), 404, contains="nobody-here")
    assert_error(db_client.get("/api/exercises/NOT%20a%20slug"), 404)


# --------------------------------------------------------------------------- history and rollback

TARGET_2 = small_scene(title="warm it up", lights=[{"position": [1, 2, 3, 0], "diffuse": [0.9, 0.6, 0.2, 1]}])
VERSION_FIELDS = {"version", "action", "rolled_back_to", "written", "title"}


def test_the_history_and_one_version(db_client: TestClient) -> None:
    created = db_client.post("/api/exercises", json=new_exercise(), headers=AUTH).json()
    db_client.patch("/api/exercises/warm-light", headers=AUTH,
                    json={"version": 1, "title": "Warmer", "target_scene": TARGET_2,
                          "tolerance": {"max_channel_diff": 6, "min_matching": 0.99}})
    assert db_client.delete("/api/exercises/warm-light", params={"version": 2}, headers=AUTH).status_code == 204
    history = db_client.get("/api/exercises/warm-light/versions", headers=AUTH)
    assert history.status_code == 200, history.text
    body = history.json()
    assert set(body) == {"slug", "current_version", "deleted", "data", "count"}
    assert body["slug"] == "warm-light" and body["current_version"] == 3 and body["count"] == 3
    assert body["deleted"] is not None
    assert all(set(v) == VERSION_FIELDS and v["rolled_back_to"] is None for v in body["data"])
    assert [(v["version"], v["action"], v["title"]) for v in body["data"]] == [
        (3, "delete", "Warmer"), (2, "update", "Warmer"), (1, "create", "A warm light")]
    assert body["data"][2]["written"] == created["created"]

    first = db_client.get("/api/exercises/warm-light/versions/1", headers=AUTH)
    assert first.status_code == 200, first.text
    v1 = first.json()
    assert set(v1) == VERSION_FIELDS | {"slug", "description", "author", "start_scene", "target_scene", "unlocked",
                                        "hints", "tolerance"}
    assert {k: v1[k] for k in ("slug", "title", "description", "author", "start_scene", "target_scene", "unlocked",
                               "hints", "tolerance")} == {k: created[k] for k in ("slug", "title", "description",
                                                                                   "author", "start_scene",
                                                                                   "target_scene", "unlocked",
                                                                                   "hints", "tolerance")}
    assert v1["version"] == 1 and v1["action"] == "create" and v1["written"] == created["created"]
    v2 = db_client.get("/api/exercises/warm-light/versions/2", headers=AUTH).json()
    assert v2["target_scene"] == TARGET_2 and v2["start_scene"] == START
    assert v2["tolerance"] == {"max_channel_diff": 6, "min_matching": 0.99} and v2["action"] == "update"
    assert_error(db_client.get("/api/exercises/warm-light/versions/9", headers=AUTH), 404, contains="1..3")
    assert_error(db_client.get("/api/exercises/warm-light/versions/0", headers=AUTH), 422, "version")
    for url in ("/api/exercises/nobody-here/versions", "/api/exercises/nobody-here/versions/1",
                "/api/exercises/NOT%20a%20slug/versions", "/api/exercises/NOT%20a%20slug/versions/1"):
        assert_error(db_client.get(url, headers=AUTH), 404, contains="no exercise")


def test_rollback_brings_a_version_back_and_keeps_the_attempts(db_client: TestClient, target_png: bytes) -> None:
    db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    assert check(db_client, "warm-light", TARGET, target_png).json()["passed"] is True  # at version 1
    db_client.patch("/api/exercises/warm-light", headers=AUTH,
                    json={"version": 1, "title": "Warmer", "author": "Edsger", "target_scene": TARGET_2})
    db_client.patch("/api/exercises/warm-light", headers=AUTH,
                    json={"version": 2, "tolerance": {"max_channel_diff": 8}, "hints": {}})

    rolled = db_client.post("/api/exercises/warm-light/rollback", json={"to_version": 1, "version": 3}, headers=AUTH)
    assert rolled.status_code == 200, rolled.text
    body = rolled.json()
    assert set(body) == PUBLIC_FIELDS | {"target_scene", "author", "created", "updated"}
    assert body["version"] == 4 and body["title"] == "A warm light" and body["author"] == "Ada"
    assert body["target_scene"] == TARGET and body["tolerance"] is None and body["hints"] == new_exercise()["hints"]
    assert body["target_image"] == "/api/exercises/warm-light/target.png?v=4"
    assert db_client.get("/api/exercises/warm-light?full=1", headers=AUTH).json() == body
    history = db_client.get("/api/exercises/warm-light/versions", headers=AUTH).json()
    assert history["count"] == 4 and history["current_version"] == 4 and history["deleted"] is None
    assert history["data"][0]["action"] == "rollback" and history["data"][0]["rolled_back_to"] == 1
    v4 = db_client.get("/api/exercises/warm-light/versions/4", headers=AUTH).json()
    assert v4["target_scene"] == TARGET and v4["rolled_back_to"] == 1

    # the attempt at version 1 stays; the restored target is checked against again, at version 4
    again = check(db_client, "warm-light", TARGET, target_png)
    assert again.status_code == 200 and again.json()["passed"] is True, again.text
    attempts = db_client.get("/api/exercises/warm-light/attempts", headers=AUTH).json()
    assert [(a["exercise_version"], a["passed"], a["first_success"]) for a in attempts["data"]] == [
        (1, True, True), (4, True, False)]

    stale = db_client.post("/api/exercises/warm-light/rollback", json={"to_version": 2, "version": 3}, headers=AUTH)
    error = assert_error(stale, 409, "version", contains="version 3 is stale: exercise 'warm-light' is at version 4")
    assert "written by Ada at " in error["message"]
    assert stale.headers["x-current-version"] == "4"
    assert error["current"]["version"] == 4 and error["current"]["target_scene"] == TARGET
    assert_error(db_client.post("/api/exercises/warm-light/rollback", json={"to_version": 7, "version": 4},
                                headers=AUTH), 404, "to_version", contains="1..4")
    assert_error(db_client.post("/api/exercises/nobody-here/rollback", json={"to_version": 1, "version": 1},
                                headers=AUTH), 404, contains="no exercise 'nobody-here'")
    assert_error(db_client.post("/api/exercises/NOT%20a%20slug/rollback", json={"to_version": 1, "version": 1},
                                headers=AUTH), 404)
    for refused, path in (({"to_version": 1}, "version"), ({"to_version": 0, "version": 4}, "to_version"),
                          ({"to_version": 1, "version": 4, "title": "x"}, "title")):
        assert_error(db_client.post("/api/exercises/warm-light/rollback", json=refused, headers=AUTH), 422, path)
    assert db_client.get("/api/exercises/warm-light/versions", headers=AUTH).json()["count"] == 4  # nothing written


def test_rollback_restores_a_deleted_exercise(db_client: TestClient, target_png: bytes) -> None:
    db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    check(db_client, "warm-light", TARGET, target_png)
    db_client.patch("/api/exercises/warm-light", json={"version": 1, "title": "Warmer"}, headers=AUTH)
    assert db_client.delete("/api/exercises/warm-light", params={"version": 2}, headers=AUTH).status_code == 204
    assert_error(db_client.get("/api/exercises/warm-light"), 404,
                 contains="its versions are at /api/exercises/warm-light/versions and a rollback")
    assert_error(db_client.post("/api/exercises/warm-light/rollback", json={"to_version": 1, "version": 2},
                                headers=AUTH), 409, "version", contains="at version 3")
    restored = db_client.post("/api/exercises/warm-light/rollback", json={"to_version": 2, "version": 3},
                              headers=AUTH)
    assert restored.status_code == 200, restored.text
    assert restored.json()["version"] == 4 and restored.json()["title"] == "Warmer"
    student = db_client.get("/api/exercises/warm-light")
    assert student.status_code == 200 and student.json()["version"] == 4 and "target_scene" not in student.json()
    assert [e["slug"] for e in db_client.get("/api/exercises", headers=AUTH).json()["data"]] == ["warm-light"]
    history = db_client.get("/api/exercises/warm-light/versions", headers=AUTH).json()
    assert history["deleted"] is None
    assert [(v["action"], v["rolled_back_to"]) for v in history["data"]] == [
        ("rollback", 2), ("delete", None), ("update", None), ("create", None)]
    attempts = db_client.get("/api/exercises/warm-light/attempts", headers=AUTH).json()
    assert attempts["count"] == 1 and attempts["data"][0]["exercise_version"] == 1
    assert db_client.get("/api/exercises", headers=AUTH).json()["data"][0]["attempts"] == 1


# --------------------------------------------------------------------------- the check


def test_the_targets_own_render_passes(db_client: TestClient, target_png: bytes) -> None:
    db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    response = check(db_client, "warm-light", TARGET, target_png, name="  Grace   Hopper ")
    assert response.status_code == 200, response.text
    body = response.json()
    assert set(body) == {"passed", "comparison", "heatmap", "feedback", "message", "attempt"}
    assert body["passed"] is True and body["feedback"] is None
    assert body["comparison"]["agree"] is True and body["comparison"]["non_matching"] == 0
    assert body["comparison"]["renderer"] == "reference"
    assert body["heatmap"] == "data:image/png;base64," + body["comparison"]["heatmap_png_base64"]
    assert body["message"].startswith("Your image matches the target")
    assert body["attempt"]["first_success"] is True and body["attempt"]["id"] >= 1
    again = check(db_client, "warm-light", TARGET, target_png, name="Grace Hopper").json()
    assert again["passed"] is True and again["attempt"]["first_success"] is False  # the same name, trimmed
    other = check(db_client, "warm-light", TARGET, target_png, name="Alan").json()
    assert other["attempt"]["first_success"] is True


def test_the_targets_picture_sent_with_another_scene_is_no_answer(db_client: TestClient, target_png: bytes) -> None:
    db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    assert_error(check(db_client, "warm-light", START, target_png), 422, "image", "not what this scene draws")
    attempts = db_client.get("/api/exercises/warm-light/attempts", headers=AUTH).json()
    assert attempts["count"] == 0, "a refused check is no attempt"


def test_a_changed_scene_fails_with_feedback(db_client: TestClient) -> None:
    db_client.post("/api/exercises", json=new_exercise(unlocked=[*UNLOCKED, "shade_model"]), headers=AUTH)
    response = check(db_client, "warm-light", START, drawn(START))
    assert response.status_code == 200, response.text
    body = response.json()
    assert body["passed"] is False and body["comparison"]["agree"] is False
    assert body["attempt"]["first_success"] is False
    feedback = body["feedback"]
    assert set(feedback) == {"message", "terms", "mistake"} and body["message"] == feedback["message"]
    terms = feedback["terms"]
    assert 1 <= len(terms) <= 3 and (terms[0]["term"], terms[0]["light"]) == ("diffuse", 0), terms
    assert terms[0]["parameters"] == ["glLightfv(GL_LIGHT0, GL_DIFFUSE)"]  # an unlocked one
    assert feedback["mistake"] is None
    # a classic mistake, named as such: the target's light, shaded flat
    flat = {**TARGET, "shade_model": "flat"}
    mistaken = check(db_client, "warm-light", flat, drawn(flat)).json()
    assert mistaken["passed"] is False and mistaken["feedback"]["mistake"]["kind"] == "flat_shading"
    assert "GL_FLAT" in mistaken["message"]
    attempts = db_client.get("/api/exercises/warm-light/attempts", headers=AUTH).json()["data"]
    assert [a["message"] for a in attempts] == [body["message"], mistaken["message"]]


def test_a_check_without_feedback_still_has_its_verdict(db_client: TestClient, monkeypatch: pytest.MonkeyPatch) -> None:
    """When the feedback engine gives no answer in the pool's time limit, the check is answered and recorded."""
    from lightlab.api.errors import ApiError
    from lightlab.api.render_pool import FeedbackJob

    db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    jobs = db_client.app.state.lightlab.jobs  # type: ignore[attr-defined]
    real_run = jobs.run
    asked: list[FeedbackJob] = []

    async def slow_feedback(request: Any, job: Any, **kwargs: Any) -> Any:
        if isinstance(job, FeedbackJob):
            asked.append(job)
            raise ApiError(504, "the job took longer than the time limit of 30 s", failure="timeout")
        return await real_run(request, job, **kwargs)

    monkeypatch.setattr(jobs, "run", slow_feedback)
    body = check(db_client, "warm-light", START, drawn(START)).json()
    assert body["passed"] is False and body["feedback"] is None and body["message"].startswith("Not yet:")
    assert "passing needs the format's rule" in body["message"]
    assert len(asked) == 1 and asked[0].unlocked == tuple(UNLOCKED)
    assert parse_scene(asked[0].student_json) == parse_scene(START)
    assert parse_scene(asked[0].target_json) == parse_scene(TARGET)
    attempts = db_client.get("/api/exercises/warm-light/attempts", headers=AUTH).json()["data"]
    assert [(a["passed"], a["message"]) for a in attempts] == [(False, body["message"])]


def test_a_locked_change_is_refused_with_its_path(db_client: TestClient, target_png: bytes) -> None:
    db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    moved = small_scene(title="warm it up", lights=[{"position": [1, 2, 4, 0], "diffuse": [1, 0.45, 0.1, 1]}])
    error = assert_error(check(db_client, "warm-light", moved, target_png), 422, "lights.0.position")
    assert error["message"].startswith("lights.0.position is locked in this exercise (unlocked: lights.0.diffuse, "
                                       "objects.0.material.shininess)")
    orbit = {**TARGET, "camera": {"eye": [0, 1, 5]}}
    assert_error(check(db_client, "warm-light", orbit, target_png), 422, "camera.eye", contains="is locked")
    extra = {**TARGET, "lights": [*TARGET["lights"], {"diffuse": [1, 1, 1, 1]}]}
    assert_error(check(db_client, "warm-light", extra, target_png), 422, "lights", contains="1 items here")
    retitled = {**TARGET, "title": "mine"}
    assert_error(check(db_client, "warm-light", retitled, target_png), 422, "title")
    assert db_client.get("/api/exercises/warm-light/attempts", headers=AUTH).json()["count"] == 0  # no attempts


def test_check_errors(db_client: TestClient, target_png: bytes) -> None:
    db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    url = "/api/exercises/warm-light/check"
    image = {"image": ("s.png", target_png, "image/png")}
    assert_error(db_client.post(url, data={"scene": json.dumps(TARGET)}, files=image), 422, "name")
    assert_error(db_client.post(url, data={"scene": json.dumps(TARGET), "name": "  "}, files=image), 422, "name")
    assert_error(db_client.post(url, data={"scene": json.dumps(TARGET), "name": "x" * 81}, files=image), 422, "name",
                 contains="at most 80")
    assert_error(db_client.post(url, data={"name": "Ada"}, files=image), 422, "scene")
    other = {"snapshot": ("s.png", target_png, "image/png")}
    assert_error(db_client.post(url, data={"scene": json.dumps(TARGET), "name": "Ada"}, files=other), 422, "image")
    assert_error(db_client.post(url, data={"scene": json.dumps(TARGET), "name": "Ada", "image": "x"}, files=other),
                 422, "image", contains="not a text field")
    assert_error(db_client.post(url, data={"scene": "{", "name": "Ada"}, files=image), 400, "scene")
    bad = small_scene(lights=[{"spot_exponent": 200}])
    assert_error(db_client.post(url, data={"scene": json.dumps(bad), "name": "Ada"}, files=image), 422,
                 "scene.lights[0].spot_exponent")
    small = png_bytes(np.zeros((10, 10, 3), dtype=np.uint8))
    assert_error(check(db_client, "warm-light", TARGET, small), 422, "image", contains="64x48")
    assert_error(check(db_client, "warm-light", TARGET, b"not a png at all"), 400, "image")
    assert_error(db_client.post(url, json={"scene": TARGET}), 400, contains="multipart")
    assert_error(check(db_client, "nobody", TARGET, target_png), 404, contains="nobody")
    assert db_client.get("/api/exercises/warm-light/attempts", headers=AUTH).json()["count"] == 0


def test_a_looser_tolerance_passes_what_the_strict_rule_fails(db_client: TestClient, target_png: bytes) -> None:
    db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    pixels = read_png(target_png).astype(np.int16)
    brighter = png_bytes(np.clip(pixels + 6, 0, 255).astype(np.uint8))
    strict = check(db_client, "warm-light", TARGET, brighter).json()
    assert strict["passed"] is False and strict["comparison"]["non_matching_inside"] > 0
    edited = db_client.patch("/api/exercises/warm-light", json={"version": 1, "tolerance": {"max_channel_diff": 8}},
                             headers=AUTH)
    assert edited.status_code == 200, edited.text
    loose = check(db_client, "warm-light", TARGET, brighter).json()
    assert loose["passed"] is True and loose["comparison"]["non_matching"] == 0
    assert "this exercise's tolerance" in loose["message"] and "8/255" in loose["message"]
    attempts = db_client.get("/api/exercises/warm-light/attempts", headers=AUTH).json()["data"]
    assert [(a["exercise_version"], a["passed"]) for a in attempts] == [(1, False), (2, True)]


# --------------------------------------------------------------------------- the target image and the attempts


def test_the_target_image_is_cached(db_client: TestClient, target_png: bytes) -> None:
    db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    first = db_client.get("/api/exercises/warm-light/target.png?v=1")
    assert first.status_code == 200, first.text
    assert first.headers["content-type"] == "image/png" and first.headers["x-lightlab-cache"] == "miss"
    assert np.array_equal(read_png(first.content), read_png(target_png))
    second = db_client.get("/api/exercises/warm-light/target.png")
    assert second.headers["x-lightlab-cache"] == "hit" and second.headers["etag"] == first.headers["etag"]
    assert db_client.get("/api/exercises/warm-light/target.png",
                         headers={"If-None-Match": first.headers["etag"]}).status_code == 304
    # the target scene is the student's to find: its ETag is no key a guessed scene gives through /api/render,
    # which neither answers 304 for it nor says "hit"
    guess = db_client.post("/api/render", json=TARGET, headers={"If-None-Match": first.headers["etag"]})
    assert guess.status_code == 200 and guess.headers["etag"] != first.headers["etag"]
    assert guess.headers["x-lightlab-cache"] == "miss"
    db_client.patch("/api/exercises/warm-light", json={"version": 1, "title": "Only the title"}, headers=AUTH)
    assert db_client.get("/api/exercises/warm-light/target.png").headers["etag"] == first.headers["etag"]
    new_target = small_scene(title="warm it up", lights=[{"position": [1, 2, 3, 0], "diffuse": [1, 0.2, 0.1, 1]}])
    db_client.patch("/api/exercises/warm-light", json={"version": 2, "target_scene": new_target}, headers=AUTH)
    changed = db_client.get("/api/exercises/warm-light/target.png")
    assert changed.headers["etag"] != first.headers["etag"]
    assert np.array_equal(read_png(changed.content), read_png(drawn(new_target)))
    assert_error(db_client.get("/api/exercises/nobody/target.png"), 404)


def test_the_attempts_as_json_and_csv(db_client: TestClient, target_png: bytes) -> None:
    db_client.post("/api/exercises", json=new_exercise(), headers=AUTH)
    wrong = drawn(START)
    for name, image in (("Ada", wrong), ("=HYPERLINK(\"x\")", target_png), ("Ada", target_png), ("Ada", target_png),
                        ("Bob", wrong)):
        assert check(db_client, "warm-light", START if image is wrong else TARGET, image, name).status_code == 200
    body = db_client.get("/api/exercises/warm-light/attempts", headers=AUTH).json()
    assert body["count"] == 5
    rows = body["data"]
    assert set(rows[0]) == {"id", "name", "at", "exercise_version", "passed", "first_success", "message"}
    assert [(r["name"], r["passed"], r["first_success"]) for r in rows] == [
        ("Ada", False, False), ("=HYPERLINK(\"x\")", True, True), ("Ada", True, True), ("Ada", True, False),
        ("Bob", False, False)]
    assert [r["at"] for r in rows] == sorted(r["at"] for r in rows) and all(r["message"] for r in rows)
    assert db_client.get("/api/exercises", headers=AUTH).json()["data"][0]["attempts"] == 5

    response = db_client.get("/api/exercises/warm-light/attempts?format=csv", headers=AUTH)
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/csv")
    assert 'filename="warm-light-attempts.csv"' in response.headers["content-disposition"]
    table = list(csv.reader(io.StringIO(response.text)))
    assert table[0] == ["name", "at", "passed", "message", "first_success", "exercise_version"]
    assert [(r[0], r[2], r[4], r[5]) for r in table[1:]] == [
        ("Ada", "false", "false", "1"), ("'=HYPERLINK(\"x\")", "true", "true", "1"), ("Ada", "true", "true", "1"),
        ("Ada", "true", "false", "1"), ("Bob", "false", "false", "1")]
    assert table[1][3] == rows[0]["message"] and [r[1] for r in table[1:]] == [r["at"] for r in rows]
    assert_error(db_client.get("/api/exercises/warm-light/attempts?format=xml", headers=AUTH), 422, "format")
    assert_error(db_client.get("/api/exercises/nobody/attempts", headers=AUTH), 404)


# --------------------------------------------------------------------------- the database


def test_exercises_survive_a_restart(make_client: Client, database_url: str | None, target_png: bytes) -> None:
    first = make_client(database_url=database_url)
    first.post("/api/exercises", json=new_exercise(), headers=AUTH)
    check(first, "warm-light", TARGET, target_png)
    before = first.get("/api/exercises/warm-light?full=1", headers=AUTH).json()
    first.__exit__(None, None, None)
    second = make_client(database_url=database_url)
    assert second.get("/api/exercises/warm-light?full=1", headers=AUTH).json() == before
    assert second.get("/api/exercises/warm-light/attempts", headers=AUTH).json()["data"][0]["first_success"] is True
    assert second.get("/api/health").json()["database_revision"] == HEAD


def test_a_presets_database_upgrades_to_exercises(engine_url: str) -> None:
    """A database made by the first migration keeps its presets and gains the exercise tables."""
    engine = make_engine(engine_url)
    try:
        with engine.begin() as connection:
            cfg = alembic_config()
            cfg.attributes["connection"] = connection
            command.upgrade(cfg, "0001_presets")
        sessions = session_factory(engine)
        with sessions() as session:
            crud.create_preset(session, slug="old", content=crud.Content(title="Old", description="", author="",
                                                                          tags=[], scene=small_scene()))
        assert upgrade(engine) == HEAD
        with sessions() as session:
            assert crud.get_preset(session, slug="old").title == "Old"
            data = crud.ExerciseData(title="E", description="", author="", start_scene=START, target_scene=TARGET,
                                     unlocked=UNLOCKED, hints={}, tolerance=None)
            assert crud.create_exercise(session, slug="e", data=data).version == 1
            attempt, first = crud.record_attempt(session, slug="e", version=1, name="Ada", passed=True, message="ok",
                                                 figures={"agree": True})
            assert first and attempt.at.tzinfo is not None
    finally:
        engine.dispose()


def test_an_exercises_database_upgrades_to_rollbacks(engine_url: str) -> None:
    """The versions written before rollbacks existed read as no rollback, and can be rolled back to."""
    engine = make_engine(engine_url)
    try:
        with engine.begin() as connection:
            cfg = alembic_config()
            cfg.attributes["connection"] = connection
            command.upgrade(cfg, "0002_exercises")
            stamp = crud.now()
            content = {"title": "E", "description": "", "author": "", "start_scene": START, "target_scene": TARGET,
                       "unlocked": UNLOCKED, "hints": {}, "tolerance": None}
            # Core inserts of the columns 0002 has (the models have one more)
            connection.execute(insert(Exercise).values(slug="e", version=2, created=stamp, updated=stamp, deleted=None,
                                                       **{**content, "title": "E2"}))
            for version, title in ((1, "E"), (2, "E2")):
                connection.execute(insert(ExerciseVersion).values(
                    slug="e", version=version, action="create" if version == 1 else "update", written=stamp,
                    **{**content, "title": title}))
        assert upgrade(engine) == HEAD
        with session_factory(engine)() as session:
            exercise, rows = crud.list_exercise_versions(session, slug="e")
            assert exercise.version == 2 and [(r.version, r.rolled_back_to) for r in rows] == [(2, None), (1, None)]
            rolled = crud.rollback_exercise(session, slug="e", to_version=1, expected_version=2)
            assert rolled.version == 3 and rolled.title == "E"
            assert crud.get_exercise_version(session, slug="e", version=3).rolled_back_to == 1
    finally:
        engine.dispose()


def test_the_routes_are_documented(client: TestClient) -> None:
    doc = client.get("/openapi.json").json()
    expected = {
        ("/api/exercises", "get"): {"200", "401", "403"},
        ("/api/exercises", "post"): {"201", "400", "401", "403", "409", "413", "422"},
        ("/api/exercises/{slug}", "get"): {"200", "401", "403", "404"},
        ("/api/exercises/{slug}", "patch"): {"200", "401", "403", "404", "409", "422"},
        ("/api/exercises/{slug}", "delete"): {"204", "401", "403", "404", "409"},
        ("/api/exercises/{slug}/target.png", "get"): {"200", "304", "404", "503", "504"},
        ("/api/exercises/{slug}/check", "post"): {"200", "400", "404", "413", "422", "503", "504"},
        ("/api/exercises/{slug}/attempts", "get"): {"200", "401", "403", "404"},
        ("/api/exercises/{slug}/versions", "get"): {"200", "401", "403", "404"},
        ("/api/exercises/{slug}/versions/{version}", "get"): {"200", "401", "403", "404", "422"},
        ("/api/exercises/{slug}/rollback", "post"): {"200", "400", "401", "403", "404", "409", "413", "422"},
    }
    for (path, method), statuses in expected.items():
        operation = doc["paths"][path][method]
        assert statuses <= set(operation["responses"]), (path, method, set(operation["responses"]))
        assert operation.get("summary") and operation.get("description"), (path, method)
        for status, response in operation["responses"].items():
            if status.startswith(("4", "5")):
                assert response["content"]["application/json"]["schema"] == {
                    "$ref": "#/components/schemas/ErrorResponse"}, (path, method, status)
    body = doc["paths"]["/api/exercises/{slug}/check"]["post"]["requestBody"]["content"]["multipart/form-data"]
    assert body["schema"]["required"] == ["scene", "image", "name"]
    attempts = doc["paths"]["/api/exercises/{slug}/attempts"]["get"]["responses"]["200"]["content"]
    assert {"application/json", "text/csv"} <= set(attempts)
    assert "target_scene" not in doc["components"]["schemas"]["ExercisePublic"]["properties"]

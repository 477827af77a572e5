"""The course through the API: `GET /api/course`, and each lesson's place, things to try and fix."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

from lightlab.presets import load_lessons
from support import small_scene


def lesson_file(slug: str, **fields: Any) -> dict[str, Any]:
    return {"slug": slug, "title": slug.replace("-", " "), "description": "glEnable(GL_LIGHTING).", "author": "t",
            "tags": ["test"], "created": "2026-12-01T00:00:00Z", "updated": "2026-12-01T00:00:00Z",
            "things_to_try": ["Turn GL_LIGHT0 off."], "scene": small_scene(), **fields}


def write(folder: Path, files: list[dict[str, Any]], course: dict[str, Any]) -> Path:
    folder.mkdir()
    for f in files:
        (folder / f"{f['slug']}.json").write_text(json.dumps(f))
    (folder / "course.json").write_text(json.dumps(course))
    return folder


FIX = {"mistake": "light 0 off", "fix": "light 0 on", "scene": small_scene(),
       "differs": {"box": [0.2, 0.2, 0.8, 0.8], "at_least": 0.5}}


def test_the_course_orders_the_lessons_and_each_knows_its_neighbours(
        tmp_path: Path, make_client: Callable[..., TestClient]) -> None:
    folder = write(tmp_path / "lessons", [lesson_file("one"), lesson_file("two"), lesson_file("three"),
                                          lesson_file("oops", fix=FIX)],
                   {"chapters": [{"title": "First", "lessons": ["two", "one"]},
                                 {"title": "Then", "lessons": ["three"]}], "mistakes": ["oops"]})
    client = make_client(lessons_dir=folder)
    course = client.get("/api/course").json()
    assert course == {
        "chapters": [{"title": "First", "lessons": [{"slug": "two", "title": "two", "number": 1},
                                                    {"slug": "one", "title": "one", "number": 2}]},
                     {"title": "Then", "lessons": [{"slug": "three", "title": "three", "number": 3}]}],
        "mistakes": [{"slug": "oops", "title": "oops", "number": 1}]}
    one = client.get("/api/presets/one").json()
    assert one["course"] == {"path": "course", "number": 2, "total": 3, "chapter": "First",
                             "previous": "two", "next": "three"}
    assert one["things_to_try"] == ["Turn GL_LIGHT0 off."] and one["fix"] is None
    oops = client.get("/api/presets/oops").json()
    assert oops["course"]["path"] == "mistakes" and oops["course"]["previous"] is None
    assert oops["fix"]["mistake"] == "light 0 off" and oops["fix"]["differs"] == [0.2, 0.2, 0.8, 0.8]
    assert oops["fix"]["scene"]["description"] == "glEnable(GL_LIGHTING)."  # the lesson's text travels with it
    listed = {p["slug"]: p for p in client.get("/api/presets").json()["data"]}
    assert listed["three"]["course"]["number"] == 3 and listed["three"]["course"]["next"] is None
    assert client.get("/api/health").json()["lesson_errors"] == []


def test_what_is_wrong_with_a_course_is_named_and_the_rest_still_loads(tmp_path: Path) -> None:
    folder = write(tmp_path / "lessons",
                   [lesson_file("one"), lesson_file("two", things_to_try=[]), lesson_file("oops", fix=FIX),
                    lesson_file("alone")],
                   {"chapters": [{"title": "A", "lessons": ["one", "missing", "one", "oops", "two"]}],
                    "mistakes": ["one"]})
    lessons = load_lessons(folder)
    errors = [why for name, why in lessons.errors if name == "course.json"]
    assert errors == [
        "chapters[0].lessons[1]: no lesson 'missing' loaded",
        "chapters[0].lessons[2]: 'one' is listed twice",
        "chapters[0].lessons[3]: 'oops' has a fix: list it under mistakes",
        "chapters[0].lessons[4]: 'two' has no things_to_try (a lesson of the course needs some)",
        "mistakes[0]: 'one' is listed twice",
        "lesson 'alone' is on no path: list it in a chapter or under mistakes",
        "lesson 'oops' is on no path: list it in a chapter or under mistakes",
    ]
    assert [slug for _, slugs in lessons.course.chapters for slug in slugs] == ["one", "two"]


def test_a_fix_of_another_size_is_refused_by_name(tmp_path: Path) -> None:
    other = {**FIX, "scene": small_scene(viewport={"width": 40, "height": 30})}
    folder = write(tmp_path / "lessons", [lesson_file("one"), lesson_file("oops", fix=other)],
                   {"chapters": [{"title": "A", "lessons": ["one"]}], "mistakes": ["oops"]})
    lessons = load_lessons(folder)
    assert ("oops.json", "fix.scene.viewport: must be the mistake's own size, so the two images can be compared") \
        in lessons.errors
    bad_box = {**FIX, "differs": {"box": [0.5, 0, 0.4, 1], "at_least": 0.5}}
    (folder / "oops.json").write_text(json.dumps(lesson_file("oops", fix=bad_box)))
    errors = load_lessons(folder).errors
    assert any(name == "oops.json" and "fix.differs" in why and "x0 < x1" in why for name, why in errors), errors


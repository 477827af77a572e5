"""The lesson presets shipped with the lab: they load, cover the course, render, and a bad file is skipped by name."""

from __future__ import annotations

import json
import logging
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from lightlab.compare import read_png
from lightlab.presets import LESSONS_DIR, load_lessons
from support import small_scene

# the first lessons: links and other tests use these slugs, so they stay (tests/test_course.py checks the course)
TOPICS = {
    "flat-vs-smooth", "depth-test-off", "point-directional-spot", "spot-exponent-cutoff", "attenuation",
    "shininess-specular", "two-sided-bowl", "front-face-culling", "normalize-scaled", "light-frames",
    "local-viewer", "separate-specular", "color-material", "utah-teapot",
}


def test_every_shipped_lesson_loads() -> None:
    lessons = load_lessons()
    assert lessons.errors == []
    assert set(lessons.lessons) >= TOPICS
    on_a_path = {slug for _, slugs in lessons.course.chapters for slug in slugs} | set(lessons.course.mistakes)
    assert set(lessons.lessons) == on_a_path
    for slug, lesson in lessons.lessons.items():
        assert lesson.file == f"{slug}.json"
        assert 0 < len(lesson.title) <= 80 and len(lesson.description) >= 300
        assert lesson.tags and lesson.author


def test_every_lesson_renders_within_the_default_limits(make_client: Callable[..., TestClient]) -> None:
    client = make_client(render_workers=2)
    for summary in client.get("/api/presets").json()["data"]:
        scene = client.get(f"/api/presets/{summary['slug']}").json()["scene"]
        response = client.post("/api/render", json=scene)
        assert response.status_code == 200, (summary["slug"], response.text)
        viewport = scene.get("viewport", {"width": 512, "height": 512})
        image = read_png(response.content)
        assert image.shape == (viewport.get("height", 512), viewport.get("width", 512), 3)
        assert image.max() > 50, summary["slug"]  # something lit is in view


def test_a_bad_lesson_file_is_reported_by_name_and_the_rest_load(
        make_client: Callable[..., TestClient], tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    lessons = tmp_path / "lessons"
    lessons.mkdir()
    for slug in ("flat-vs-smooth", "attenuation"):
        shutil.copy(LESSONS_DIR / f"{slug}.json", lessons)
    good = json.loads((LESSONS_DIR / "flat-vs-smooth.json").read_text())

    def write(name: str, **changes: object) -> None:
        (lessons / name).write_text(json.dumps({**good, "slug": name.removesuffix(".json"), **changes}))

    (lessons / "broken.json").write_text('{"slug": "broken", ')
    write("bad-scene.json", scene=small_scene(lights=[{"spot_cutoff": 100}]))
    write("missing-asset.json", scene=small_scene(objects=[{"mesh": {"asset": "dragon"}}]))
    write("wrong-name.json", slug="another-name")
    write("extra-field.json", colour="red")
    write("Bad_Slug.json")
    write("no-title.json", title="")
    with caplog.at_level(logging.ERROR, logger="lightlab.presets"):
        client = make_client(lessons_dir=lessons)
    logged = "\n".join(r.getMessage() for r in caplog.records)
    expected = {"broken.json": "not valid JSON", "bad-scene.json": "scene.lights[0].spot_cutoff",
                "missing-asset.json": "scene.objects[0].mesh.asset", "wrong-name.json": "slug",
                "extra-field.json": "colour", "Bad_Slug.json": "slug", "no-title.json": "title"}
    for name, why in expected.items():
        line = next((line for line in logged.splitlines() if name in line), None)
        assert line is not None and why in line, (name, logged)
    listed = {p["slug"] for p in client.get("/api/presets").json()["data"]}
    assert listed == {"flat-vs-smooth", "attenuation"}
    health = client.get("/api/health").json()
    assert health["lessons"] == 2 and len(health["lesson_errors"]) == len(expected)


def test_a_missing_lessons_folder_is_no_lessons(make_client: Callable[..., TestClient], tmp_path: Path) -> None:
    client = make_client(lessons_dir=tmp_path / "nowhere")
    assert client.get("/api/presets").json() == {"data": [], "count": 0, "unavailable": None}


def test_a_lesson_scene_carries_the_lesson_text(client: TestClient) -> None:
    """A shared link or the cross-check gets the scene alone: the lesson text must travel in it."""
    for summary in client.get("/api/presets").json()["data"]:
        if summary["source"] != "lesson":
            continue
        preset = client.get(f"/api/presets/{summary['slug']}").json()
        assert preset["scene"]["description"] == preset["description"], summary["slug"]


def test_a_lesson_file_is_checked_like_a_preset(tmp_path: Path) -> None:
    """Tags as for an instructor preset (unique lowercase slugs); assets resolved, primitives not built."""
    from lightlab.presets import Lesson, load_lesson

    good = json.loads((LESSONS_DIR / "flat-vs-smooth.json").read_text())

    def load(name: str, **changes: object) -> Lesson:
        path = tmp_path / f"{name}.json"
        path.write_text(json.dumps({**good, "slug": name, **changes}))
        return load_lesson(path)

    with pytest.raises(ValueError, match=r"tags: .*listed twice"):
        load("dup-tags", tags=["light", "light"])
    with pytest.raises(ValueError, match=r"^tags\[1\]: "):
        load("bad-tag", tags=["light", "Not A Tag"])
    with pytest.raises(ValueError, match="a lesson file must be a JSON object"):
        (tmp_path / "list.json").write_text("[1, 2]")
        load_lesson(tmp_path / "list.json")
    with pytest.raises(ValueError, match=r"^scene\.objects\[0\]\.mesh\.asset: "):
        load("no-asset", scene=small_scene(objects=[{"mesh": {"asset": "dragon"}}]))
    assert load("teapot", scene=small_scene(objects=[{"mesh": {"asset": "teapot"}}])).slug == "teapot"

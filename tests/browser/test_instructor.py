"""Instructors at work in the page, end to end against the real service, on SQLite and on PostgreSQL.

Each backend gets its own `lightlab` service (the built frontend and the API, in a thread on a free
loopback port) on a fresh database: SQLite in a temporary data folder, or a new database on the
PostgreSQL server of LIGHTLAB_TEST_POSTGRES_URL (scripts/postgres.sh starts one; without it the
PostgreSQL runs are skipped, except in CI, where they must run). A second instructor's edit is a
direct PATCH through httpx; everything else is done in the page as an instructor does it.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx
import pytest

from lightlab.loopback import throwaway_database

from .conftest import DIST, LabPage, pick_preset, serving
from .controls import set_through_page, value_at, wait_for
from .test_layout_and_access import axe_violations

TOKEN = "instructor-flow-token-0123"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
LESSON_READ_ONLY = "lessons ship with the lab and are read-only: save a copy as your own preset"

SCENE: dict[str, Any] = {
    "format": "lightlab-scene/1", "title": "Instructor test", "description": "One spot on a sphere.",
    "viewport": {"width": 160, "height": 120}, "camera": {"eye": [0, 1, 4]},
    "lights": [{"position": [0, 2, 2, 1], "diffuse": [0.8, 0.8, 0.8, 1], "spot_cutoff": 40,
                "spot_direction": [0, -1, -1]}],
    "objects": [{"mesh": {"primitive": "sphere", "slices": 24, "stacks": 12},
                 "material": {"diffuse": [0.3, 0.5, 0.9, 1]}}],
}


@contextmanager
def postgres_database() -> Iterator[str]:
    """A fresh database on the test server, dropped afterwards."""
    url = os.environ.get("LIGHTLAB_TEST_POSTGRES_URL")
    if not url:
        if os.environ.get("CI") == "true":
            pytest.fail("LIGHTLAB_TEST_POSTGRES_URL is not set: in CI the instructor flow must run on PostgreSQL "
                        "(scripts/test.sh sources scripts/postgres.sh, which sets it)")
        pytest.skip("PostgreSQL: set LIGHTLAB_TEST_POSTGRES_URL (`LIGHTLAB_POSTGRES=1 source scripts/postgres.sh`)")
    with throwaway_database(url, "lightlab_b") as database_url:
        yield database_url


@contextmanager
def serve(data_dir: Path, database_url: str | None) -> Iterator[str]:
    """The service on `database_url` (None: SQLite in `data_dir`), with the built frontend: its URL."""
    from lightlab.api import create_app
    from lightlab.api.config import Settings

    app = create_app(Settings(data_dir=data_dir, database_url=database_url, frontend_dir=DIST, render_prestart=False,
                              render_workers=1, instructor_token=TOKEN))
    with serving(app, "lightlab-instructor-server") as url:
        yield url


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def service(request: pytest.FixtureRequest) -> Iterator[str]:
    """The service on a fresh database of one backend: its URL."""
    with tempfile.TemporaryDirectory(prefix="lightlab-instructor-") as tmp:
        if request.param == "sqlite":
            with serve(Path(tmp), None) as url:
                yield url
            return
        # the server stops before its database is dropped
        with postgres_database() as database, serve(Path(tmp), database) as url:
            yield url


class TrackedLab(LabPage):
    """The lab in a tab that keeps every address it asks for."""

    def __init__(self, page: Any, url: str) -> None:
        super().__init__(page, url)
        self.requests: list[str] = []
        page.on("request", lambda r: self.requests.append(r.url))


@pytest.fixture
def lab(chromium: Any, service: str) -> Iterator[TrackedLab]:
    """A new tab (its own sessionStorage) on the service."""
    page = chromium.new_page()
    lab = TrackedLab(page, service)
    lab.open()
    try:
        yield lab
    finally:
        page.close()


def dialog(lab: LabPage) -> Any:
    return lab.page.locator("#instructor-dialog")


def sign_in(lab: LabPage, token: str = TOKEN, name: str = "Ada") -> None:
    page = lab.page
    page.locator("#instructor").click()
    page.locator("#instructor-token").fill(token)
    page.locator("#instructor-name").fill(name)
    dialog(lab).locator("button[type=submit]").click()


def action(lab: LabPage, name: str) -> Any:
    """A button of the instructor dialog, by its data-action, once it is there."""
    button = dialog(lab).locator(f'button[data-action="{name}"]')
    button.wait_for(timeout=30_000)
    return button


def open_instructor(lab: LabPage) -> None:
    if not dialog(lab).evaluate("d => d.open"):
        lab.page.locator("#instructor").click()
    action(lab, "save-as")


def save_as_preset(lab: LabPage, title: str, tags: str) -> str:
    open_instructor(lab)
    action(lab, "save-as").click()
    lab.page.locator("#preset-title").fill(title)
    slug = str(lab.page.locator("#preset-slug").input_value())
    lab.page.locator("#preset-tags").fill(tags)
    action(lab, "create").click()
    lab.page.wait_for_function("(slug) => new URLSearchParams(location.search).get('preset') === slug", arg=slug,
                               timeout=30_000)
    return slug


def edit_by_another_instructor(service: str, slug: str, version: int) -> dict[str, Any]:
    scene = httpx.get(f"{service}/api/presets/{slug}").json()["scene"]
    scene["lights"][0]["diffuse"] = [1, 0, 0, 1]
    answer = httpx.patch(f"{service}/api/presets/{slug}", headers=AUTH, json={
        "version": version, "title": "Grace's spot", "author": "Grace", "scene": scene})
    assert answer.status_code == 200, answer.text
    return dict(answer.json())


def save_changes(lab: LabPage) -> None:
    open_instructor(lab)
    action(lab, "save-changes").click()
    action(lab, "update").click()


def assert_token_kept_for_the_tab_only(lab: TrackedLab) -> None:
    page = lab.page
    assert TOKEN not in page.evaluate("() => JSON.stringify(Object.entries(localStorage))"), "not in localStorage"
    assert TOKEN not in page.evaluate("() => document.cookie")
    assert TOKEN not in page.url
    assert lab.requests and not [u for u in lab.requests if TOKEN in u], "the token is in no address asked for"


# --------------------------------------------------------------------------- the whole flow


def test_an_instructor_saves_edits_meets_a_stale_edit_rolls_back_and_deletes(lab: TrackedLab, service: str) -> None:
    page = lab.page
    lab.load(SCENE)

    # a wrong token is refused, with what is wrong, and nothing is kept
    sign_in(lab, token="not-the-token")
    refusal = dialog(lab).locator(".instructor-error")
    refusal.wait_for()
    assert "the instructor token is wrong" in refusal.inner_text()
    assert axe_violations(lab) == [], "signing in"
    assert page.evaluate("() => sessionStorage.length") == 0
    assert page.locator("#instructor").inner_text() == "Instructor"
    page.locator("#instructor-token").fill(TOKEN)
    dialog(lab).locator("button[type=submit]").click()
    action(lab, "save-as")
    assert page.locator("#instructor").inner_text() == "Instructor: Ada"
    assert TOKEN in page.evaluate("() => JSON.stringify(Object.entries(sessionStorage))"), "kept for this tab"
    # a scene of no preset has nothing to edit yet, and says so
    assert action(lab, "save-changes").is_disabled()
    assert "save it as a preset first" in dialog(lab).locator("#instructor-refusal").inner_text()

    # save the scene as a preset: the slug comes from the title
    slug = save_as_preset(lab, "Instructor spot test", "spot, instructor-test")
    assert slug == "instructor-spot-test"
    saved = httpx.get(f"{service}/api/presets/{slug}").json()
    assert (saved["version"], saved["author"], saved["tags"], saved["source"]) == (
        1, "Ada", ["spot", "instructor-test"], "instructor")
    assert saved["scene"]["lights"][0]["diffuse"] == [0.8, 0.8, 0.8, 1]
    assert saved["description"] == "One spot on a sphere."

    # open it from the gallery, change it; meanwhile another instructor edits it
    pick_preset(lab, slug)
    wait_for(lab, "s.title === 'Instructor spot test'")
    edit_by_another_instructor(service, slug, 1)
    set_through_page(lab, "lights.0.diffuse", [0, 1, 0, 1])
    wait_for(lab, "s.lights[0].diffuse[1] === 1 && s.lights[0].diffuse[0] === 0")

    # saving names the other author; writing over it saves the page's scene as the next version
    save_changes(lab)
    stale = dialog(lab).locator(".stale-message")
    stale.wait_for(timeout=30_000)
    assert "Grace changed this preset at" in stale.inner_text() and "(version 2)" in stale.inner_text()
    assert httpx.get(f"{service}/api/presets/{slug}").json()["version"] == 2, "nothing written yet"
    assert axe_violations(lab) == [], "the conflict"
    action(lab, "write-over").click()
    page.wait_for_function("() => !document.getElementById('instructor-dialog').open", timeout=30_000)
    written = httpx.get(f"{service}/api/presets/{slug}").json()
    assert (written["version"], written["author"], written["title"]) == (3, "Ada", "Instructor spot test")
    assert written["scene"]["lights"][0]["diffuse"] == [0, 1, 0, 1]

    # the history: every version, and what version 2 changed from version 1
    open_instructor(lab)
    action(lab, "history").click()
    rows = dialog(lab).locator("table.versions tbody tr")
    rows.first.wait_for(timeout=30_000)
    assert [r.split("\t")[:2] for r in rows.evaluate_all("rs => rs.map(r => r.innerText)")] == [
        ["Version 3", "edited"], ["Version 2", "edited"], ["Version 1", "created"]]
    dialog(lab).locator('button[data-version="2"]').click()
    changes = dialog(lab).locator(".version-detail .change-list li")
    changes.first.wait_for(timeout=30_000)
    listed = changes.all_inner_texts()
    assert 'title: "Instructor spot test" → "Grace\'s spot"' in listed, listed
    assert 'author: "Ada" → "Grace"' in listed, listed
    assert "scene lights[0].diffuse: [0.8,0.8,0.8,1] → [1,0,0,1]" in listed, listed
    assert axe_violations(lab) == [], "the history"

    # roll back to version 1: the page shows its scene again, as version 4
    dialog(lab).locator('button[data-version="1"]').click()
    action(lab, "rollback").click()
    wait_for(lab, "s.lights[0].diffuse[0] === 0.8 && s.lights[0].diffuse[1] === 0.8", timeout=30_000)
    rolled = httpx.get(f"{service}/api/presets/{slug}").json()
    assert rolled["version"] == 4 and rolled["scene"] == saved["scene"] and rolled["title"] == "Instructor spot test"
    assert value_at(lab, "lights.0.diffuse") == [0.8, 0.8, 0.8, 1]
    dialog(lab).locator('table.versions tbody tr[data-version="4"]').wait_for(timeout=30_000)
    assert "rolled back to version 1" in dialog(lab).locator('tr[data-version="4"]').inner_text()
    page.keyboard.press("Escape")
    assert page.evaluate("() => document.activeElement.id") == "instructor", "the focus goes back to the button"

    # the gallery: the preset's card with its thumbnail, and the search by tag
    page.locator("#scenes").click()
    card = page.locator(f'#scenes-dialog button[data-slug="{slug}"]')
    card.wait_for(timeout=30_000)
    assert "instructor" in card.inner_text().lower() and "instructor-test" in card.inner_text()
    search = page.locator("#gallery-search")
    search.fill("instructor-test")
    visible = page.locator("#scenes-dialog li[data-slug]:not([hidden])")
    assert visible.evaluate_all("ls => ls.map(l => l.dataset.slug)") == [slug]
    card.scroll_into_view_if_needed()
    img = card.locator("img")
    assert img.get_attribute("loading") == "lazy" and "Instructor spot test" in (img.get_attribute("alt") or "")
    page.wait_for_function("(img) => img.complete && img.naturalWidth > 0", arg=img.element_handle(), timeout=60_000)
    assert img.evaluate("i => [i.naturalWidth, i.naturalHeight]") == [192, 144]
    search.fill("spot")
    spot = visible.evaluate_all("ls => ls.map(l => l.dataset.slug)")
    listed_presets = httpx.get(f"{service}/api/presets").json()["data"]
    tagged = {p["slug"] for p in listed_presets if any(t.startswith("spot") for t in p["tags"])}
    assert slug in spot and tagged <= set(spot)
    assert len(spot) < len(listed_presets), "the search hides the others"
    assert axe_violations(lab) == [], "the gallery, searched"
    page.keyboard.press("Escape")
    assert not page.evaluate("() => document.getElementById('scenes-dialog').open")
    assert page.evaluate("() => document.activeElement.id") == "scenes"

    # delete, confirmed: gone from the service and the gallery; the scene stays, of no preset now
    open_instructor(lab)
    action(lab, "delete").click()
    action(lab, "confirm-delete").click()
    page.wait_for_function("() => !new URLSearchParams(location.search).has('preset')", timeout=30_000)
    gone = httpx.get(f"{service}/api/presets/{slug}")
    assert gone.status_code == 404 and "deleted" in gone.json()["error"]["message"]
    assert value_at(lab, "lights.0.diffuse") == [0.8, 0.8, 0.8, 1]
    page.locator("#scenes").click()
    page.locator("#scenes-dialog button[data-slug]").first.wait_for(timeout=30_000)
    assert page.locator(f'#scenes-dialog button[data-slug="{slug}"]').count() == 0
    page.keyboard.press("Escape")

    assert_token_kept_for_the_tab_only(lab)
    assert not [m for m in lab.console if m.startswith("pageerror")], lab.console


def test_loading_their_version_then_saving_and_lessons_stay_read_only(lab: TrackedLab, service: str) -> None:
    page = lab.page
    lab.load({**SCENE, "title": "Their version test"})
    sign_in(lab, name="Ada")
    action(lab, "save-as")
    slug = save_as_preset(lab, "Their version test", "demo")
    theirs = edit_by_another_instructor(service, slug, 1)
    set_through_page(lab, "lights.0.diffuse", [0, 0, 1, 1])
    wait_for(lab, "s.lights[0].diffuse[2] === 1 && s.lights[0].diffuse[0] === 0")

    save_changes(lab)
    dialog(lab).locator(".stale-message").wait_for(timeout=30_000)
    action(lab, "load-theirs").click()
    wait_for(lab, "s.lights[0].diffuse[0] === 1 && s.lights[0].diffuse[2] === 0", timeout=30_000)
    assert value_at(lab, "lights.0.diffuse") == [1, 0, 0, 1]
    assert page.locator("#scene-title").inner_text() == theirs["scene"]["title"]
    assert httpx.get(f"{service}/api/presets/{slug}").json()["version"] == 2, "loading writes nothing"

    # their version is now the one the page has: saving from it meets no conflict
    set_through_page(lab, "lights.0.diffuse", [1, 1, 0, 1])
    save_changes(lab)
    page.wait_for_function("() => !document.getElementById('instructor-dialog').open", timeout=30_000)
    now = httpx.get(f"{service}/api/presets/{slug}").json()
    assert now["version"] == 3 and now["author"] == "Ada" and now["scene"]["lights"][0]["diffuse"] == [1, 1, 0, 1]

    # a lesson: edits are refused with the reason, a copy can be saved
    lesson = next(p["slug"] for p in httpx.get(f"{service}/api/presets").json()["data"] if p["source"] == "lesson")
    pick_preset(lab, lesson)
    open_instructor(lab)
    for name in ("save-changes", "history", "delete"):
        assert action(lab, name).is_disabled(), name
    assert LESSON_READ_ONLY in dialog(lab).locator("#instructor-refusal").inner_text().lower()
    action(lab, "save-as").click()
    assert page.locator("#preset-title").input_value().endswith("(copy)")
    assert page.locator("#preset-slug").input_value() != lesson

    # signing out forgets the token
    dialog(lab).locator("button", has_text="Back").click()
    action(lab, "sign-out").click()
    page.locator("#instructor-token").wait_for()
    assert page.evaluate("() => sessionStorage.length") == 0
    assert page.locator("#instructor").inner_text() == "Instructor"
    assert_token_kept_for_the_tab_only(lab)

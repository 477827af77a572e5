"""While the service's database is unreachable, the gallery still lists the lessons and says why the
instructors' presets are missing (the service's list carries `unavailable`; here the answer is the real
list with that sentence added, as PostgreSQL being down gives it: tests/faults prove the service's side)."""

from __future__ import annotations

import json
from typing import Any

from .conftest import LabPage

WHY = ("the database is unreachable: the server is shutting down or refusing connections. Instructor presets, "
       "exercises and attempts cannot be read or written until it is back; lessons, the course, renders and "
       "comparisons still work. Try again in 5 s")


def test_the_gallery_lists_the_lessons_and_says_why_the_instructors_presets_are_missing(lab: LabPage) -> None:
    def down(route: Any) -> None:
        listing = json.loads(route.fetch().text())
        lessons = [p for p in listing["data"] if p["source"] == "lesson"]
        route.fulfill(status=200, content_type="application/json",
                      body=json.dumps({"data": lessons, "count": len(lessons), "unavailable": WHY}))

    lab.open()
    lab.page.route("**/api/presets", down)
    try:
        lab.page.locator("#scenes").click()
        section = lab.page.locator('#scenes-dialog section[data-source="instructor"]')
        section.wait_for(timeout=30_000)
        assert "cannot be listed now: the database is unreachable" in section.inner_text()
        assert lab.page.locator('#scenes-dialog section[data-source="lesson"] li').count() > 30
        lab.page.keyboard.press("Escape")
    finally:
        lab.page.unroute("**/api/presets")

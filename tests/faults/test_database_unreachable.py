"""The database unreachable: what needs it answers 503 with Retry-After and says so, the rest keeps working.

PostgreSQL: the test's own database refuses connections (`ALLOW_CONNECTIONS false`) and the server's
connections to it are terminated, as when the server is stopped or restarted; the shared server goes on
for the tests beside this one. SQLite: another process holds an exclusive write transaction on the
file (a backup, a script, a second service), so a write cannot get the lock within the busy timeout.
Meanwhile lessons, the course, renders, comparisons and thumbnails of lessons are answered as usual;
once the database is back, writes work again in the same server process, and the outage was logged
once, with its cause and without a traceback.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import httpx

from lightlab.db.session import LOCK_TIMEOUT_S
from support import small_scene

from .conftest import AUTH, UNREACHABLE, Database, compare, error_of, preset_body

LESSON = "flat-vs-smooth"


def test_writes_get_503_while_the_database_is_unreachable_and_work_when_it_is_back(database: Database) -> None:
    server = database.server(prestart=True).start()
    try:
        base = server.url
        before = httpx.post(f"{base}/api/presets", json=preset_body("before-outage", "before"), headers=AUTH,
                            timeout=30)
        assert before.status_code == 201, before.text
        rendered = httpx.post(f"{base}/api/render", json=small_scene(), timeout=60)
        assert rendered.status_code == 200, rendered.text
        pid = server.pid

        def write_new() -> httpx.Response:
            return httpx.post(f"{base}/api/presets", json=preset_body("during-outage", "during"), headers=AUTH,
                              timeout=60)

        def edit() -> httpx.Response:
            return httpx.patch(f"{base}/api/presets/before-outage", json={"version": 1, "title": "during"},
                               headers=AUTH, timeout=60)

        def timed(call: Callable[[], httpx.Response]) -> tuple[httpx.Response, float]:
            started = time.monotonic()
            response = call()
            return response, time.monotonic() - started

        works: dict[str, Callable[[], httpx.Response]] = {
            "lesson": lambda: httpx.get(f"{base}/api/presets/{LESSON}", timeout=30),
            "course": lambda: httpx.get(f"{base}/api/course", timeout=30),
            "health": lambda: httpx.get(f"{base}/api/health", timeout=30),
            "render": lambda: httpx.post(f"{base}/api/render", timeout=60,
                                         json=small_scene(clear_color=[0.1, 0.2, 0.3, 1])),  # not a cached one
            "compare": lambda: compare(base, rendered.content),
            "lesson thumbnail": lambda: httpx.get(f"{base}/api/presets/{LESSON}/thumbnail", timeout=60),
        }
        with database.unreachable(), ThreadPoolExecutor(max_workers=4) as pool:
            # the writes wait for the lock (SQLite) while everything else is asked: none of it waits for them
            writes = [pool.submit(timed, write_new), pool.submit(timed, edit)]
            answers = {name: call() for name, call in works.items()}
            read = httpx.get(f"{base}/api/presets/before-outage", timeout=60)
            listed_during = httpx.get(f"{base}/api/presets", timeout=60)
            refused = [w.result() for w in writes]

        for name, response in answers.items():
            assert response.status_code == 200, (name, response.text)
        assert answers["lesson"].json()["source"] == "lesson"
        assert answers["compare"].json()["agree"] is True
        assert answers["render"].headers["content-type"] == "image/png"

        for response, elapsed in refused:
            error = error_of(response, 503)
            assert error["message"].startswith(UNREACHABLE), error
            assert "lessons" in error["message"] and "renders" in error["message"], error
            assert int(response.headers["Retry-After"]) > 0
            # bounded: the lock timeout for SQLite, at once for a server that refuses connections
            assert elapsed < LOCK_TIMEOUT_S + 5, elapsed
        if database.backend == "sqlite":
            # WAL: readers are not blocked by a writer, so an instructor's preset can still be read
            assert read.status_code == 200 and read.json()["version"] == 1, read.text
            message = refused[0][0].json()["error"]["message"]
            assert "locked" in message and "reading them still works" in message, message
        else:
            error = error_of(read, 503)
            assert error["message"].startswith(UNREACHABLE), error

        # The list of presets still lists the lessons; while the database cannot be read it says why the
        # instructors' presets are missing (SQLite's readers are not blocked by the writer's lock).
        assert listed_during.status_code == 200, listed_during.text
        during = listed_during.json()
        assert LESSON in {p["slug"] for p in during["data"]}
        if database.backend == "sqlite":
            assert during["unavailable"] is None and "before-outage" in {p["slug"] for p in during["data"]}
        else:
            assert during["unavailable"].startswith(UNREACHABLE), during["unavailable"]

        # back: the same process writes again, at once
        assert server.pid == pid and server.process is not None and server.process.poll() is None
        again = write_new()
        assert again.status_code == 201, again.text
        edited = edit()
        assert edited.status_code == 200 and edited.json()["version"] == 2, edited.text
        listed = httpx.get(f"{base}/api/presets", timeout=30).json()
        assert {"before-outage", "during-outage"} <= {p["slug"] for p in listed["data"]}

        # logged once per cause (what each 503 said), not once per request
        causes = {r.json()["error"]["message"].split(". ")[0] for r, _ in refused}
        if database.backend == "postgresql":
            causes.add(read.json()["error"]["message"].split(". ")[0])
        log = server.log()
        assert log.count(UNREACHABLE) == len(causes), log
        assert "Traceback" not in log, log
    finally:
        server.stop()

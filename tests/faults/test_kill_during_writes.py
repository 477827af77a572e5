"""The service killed with SIGKILL in the middle of preset writes, then restarted on the same data.

Several writers create presets and edit them (their own, and one they all edit from the version they
last read) as fast as the server answers; once enough writes are answered the server and its workers
get SIGKILL together, with writes still in flight. After a restart on the same data folder and database:
every write answered 2xx is there with what it wrote; no version is half-written (each preset's versions
run 1..current without a gap, its current version is its newest version row and says the same, every
stored scene is valid); and writes work again.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Any

import httpx
from sqlalchemy import create_engine, select
from sqlalchemy.orm import Session

from lightlab.db.models import Preset, PresetVersion
from lightlab.scene import parse_scene
from support import small_scene

from .conftest import AUTH, Database, integrity_check, preset_body

WRITERS = 6
ACKED_BEFORE_KILL = 40  # answered writes before the kill
SHARED = "kill-shared"


@dataclass(frozen=True)
class Acked:
    """A write the server answered 2xx: this version of `slug` has this title."""

    slug: str
    version: int
    title: str


def scene_of(w: int, n: int) -> dict[str, Any]:
    """A scene that differs per write (so a torn one would show) and is not tiny (so a write takes a while)."""
    objects = [{"mesh": {"primitive": "sphere", "slices": 8 + (n + k) % 8, "stacks": 6},
                "transform": [{"translate": [k * 0.1, w * 0.1, -n * 0.01]}],
                "material": {"diffuse": [(w + 1) / 10, (n % 10) / 10, k / 40, 1]}} for k in range(40)]
    return small_scene(objects=objects)


class Writers:
    """`WRITERS` threads writing presets until the server stops answering."""

    def __init__(self, base: str) -> None:
        self.base = base
        self.acked: list[Acked] = []
        self.in_flight = 0
        self.in_flight_at_kill = -1
        self.unexpected: list[str] = []
        self._lock = threading.Lock()
        self.stopped = threading.Event()
        self.threads = [threading.Thread(target=self._write, args=(w,), daemon=True) for w in range(WRITERS)]

    def start(self) -> None:
        for t in self.threads:
            t.start()

    def join(self) -> None:
        self.stopped.set()
        for t in self.threads:
            t.join(timeout=60)

    def count(self) -> int:
        with self._lock:
            return len(self.acked)

    def _send(self, client: httpx.Client, method: str, path: str, body: dict[str, Any]) -> httpx.Response | None:
        with self._lock:
            self.in_flight += 1
        try:
            return client.request(method, self.base + path, json=body, headers=AUTH)
        except httpx.TransportError:
            self.stopped.set()  # the server is gone
            return None
        finally:
            with self._lock:
                self.in_flight -= 1

    def _ack(self, response: httpx.Response, title: str) -> None:
        body = response.json()
        if body["title"] != title:
            self.unexpected.append(f"{body['slug']}: answered title {body['title']!r}, not {title!r}")
        with self._lock:
            self.acked.append(Acked(body["slug"], body["version"], title))

    def _write(self, w: int) -> None:
        with httpx.Client(timeout=30) as client:
            n = 0
            own, version = "", 0
            while not self.stopped.is_set():
                n += 1
                title = f"writer {w} write {n}"
                if n % 3 == 1:  # a new preset of its own
                    slug = f"kill-w{w}-{n}"
                    response = self._send(client, "POST", "/api/presets",
                                          preset_body(slug, title, scene=scene_of(w, n)))
                    expected = {201}
                elif n % 3 == 2:  # an edit of its newest preset
                    slug = own
                    response = self._send(client, "PATCH", f"/api/presets/{slug}",
                                          {"version": version, "title": title, "scene": scene_of(w, n)})
                    expected = {200}
                else:  # an edit of the shared preset from the version it last saw: 409 when another won
                    slug = SHARED
                    try:
                        seen = client.get(f"{self.base}/api/presets/{SHARED}").json()["version"]
                    except httpx.TransportError:
                        self.stopped.set()
                        return
                    response = self._send(client, "PATCH", f"/api/presets/{SHARED}",
                                          {"version": seen, "title": title, "scene": scene_of(w, n)})
                    expected = {200, 409}
                if response is None:
                    return
                if response.status_code not in expected:
                    self.unexpected.append(f"{slug}: {response.status_code} {response.text[:300]}")
                    return
                if response.status_code in (200, 201):
                    self._ack(response, title)
                    if slug != SHARED:
                        own, version = slug, response.json()["version"]


def stored_rows(database: Database) -> tuple[list[Preset], list[PresetVersion]]:
    engine = create_engine(database.sqlalchemy_url)
    try:
        with Session(engine) as session:
            return list(session.scalars(select(Preset))), list(session.scalars(select(PresetVersion)))
    finally:
        engine.dispose()


def test_sigkill_during_preset_writes_loses_no_answered_write(database: Database) -> None:
    server = database.server().start()
    try:
        created = httpx.post(f"{server.url}/api/presets", json=preset_body(SHARED, "shared"), headers=AUTH, timeout=30)
        assert created.status_code == 201, created.text
        writers = Writers(server.url)
        writers.start()
        deadline = time.monotonic() + 60
        while writers.count() < ACKED_BEFORE_KILL and not writers.stopped.is_set():
            assert time.monotonic() < deadline, f"only {writers.count()} writes answered in 60 s"
            time.sleep(0.01)
        with writers._lock:
            writers.in_flight_at_kill = writers.in_flight
        server.kill()
        writers.join()
        assert not writers.unexpected, writers.unexpected
        assert writers.in_flight_at_kill > 0, "the kill landed between writes, not in the middle of any"

        if database.backend == "sqlite":
            assert integrity_check(database.data_dir / "lightlab.db") == "ok"
        server.start()  # the same data folder and database
        base = server.url
        with httpx.Client(base_url=base, timeout=30) as client:
            # every answered write is there, as it was answered
            for acked in writers.acked:
                version = client.get(f"/api/presets/{acked.slug}/versions/{acked.version}")
                assert version.status_code == 200, (acked, version.text)
                assert version.json()["title"] == acked.title, acked

            # nothing half-written: the stored rows, read past the API
            presets, versions = stored_rows(database)
            by_slug: dict[str, list[PresetVersion]] = {}
            for row in versions:
                by_slug.setdefault(row.slug, []).append(row)
            assert {p.slug for p in presets} == set(by_slug)
            assert {a.slug for a in writers.acked} <= set(by_slug)
            for preset in presets:
                rows = sorted(by_slug[preset.slug], key=lambda r: r.version)
                assert [r.version for r in rows] == list(range(1, len(rows) + 1)), preset.slug
                newest = rows[-1]
                assert preset.version == newest.version, preset.slug
                assert (preset.title, preset.scene) == (newest.title, newest.scene), preset.slug
                for row in rows:
                    parse_scene(row.scene)  # raises SceneError for a torn or invalid scene
                public = client.get(f"/api/presets/{preset.slug}").json()
                assert (public["version"], public["title"]) == (preset.version, preset.title)

            # and writes work after the restart
            newest_shared = max(r.version for r in by_slug[SHARED])
            edited = client.patch(f"/api/presets/{SHARED}", headers=AUTH,
                                  json={"version": newest_shared, "title": "after the restart"})
            assert edited.status_code == 200, edited.text
            assert edited.json()["version"] == newest_shared + 1
            fresh = client.post("/api/presets", headers=AUTH, json=preset_body("kill-after", "after the restart"))
            assert fresh.status_code == 201, fresh.text
    finally:
        server.stop()

"""Two `lightlab serve` replicas behind HAProxy on loopback, as on two machines: separate data folders, one
PostgreSQL database (scripts/topology.py, the load balancer running deploy/haproxy.cfg as docker-compose does).

Which replica answered a request is read from the load balancer's own log (`lab.served_by`: each request
carries a unique `probe` query string, which the lab ignores and HAProxy logs with the server it chose), and
checked against the replicas' access logs where it matters.
"""

from __future__ import annotations

import io
import os
import signal
import threading
import time
import uuid
from dataclasses import dataclass, field
from typing import Any

import httpx
from PIL import Image
from topology import Topology

from support import small_scene

# A tetrahedron, as an instructor would upload it.
TETRA_OBJ = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def probe() -> str:
    return f"probe={uuid.uuid4().hex}"


def auth(lab: Topology) -> dict[str, str]:
    return {"Authorization": f"Bearer {lab.token}"}


def preset_body(slug: str, title: str) -> dict[str, Any]:
    return {"slug": slug, "title": title, "description": "written by a replica test", "author": "replicas",
            "tags": ["replicas"], "scene": small_scene()}


def served_by_one(lab: Topology, marker: str) -> str:
    servers = lab.served_by(marker)
    assert len(servers) == 1, f"the load balancer's log has {servers} for {marker}:\n{lab.lb_log()[-3000:]}"
    return servers[0]


def other_than(lab: Topology, name: str) -> str:
    [other] = [r.name for r in lab.replicas if r.name != name]
    return other


def through_lb_on(lab: Topology, server: str, send: Any, tries: int = 8) -> tuple[httpx.Response, str]:
    """Sends `send(marker)` through the load balancer until the replica `server` answers one (leastconn with idle
    replicas takes them in turn, so the first or second try does); every answer on the way is returned to the
    caller's checks through `send` itself."""
    for _ in range(tries):
        marker = probe()
        response = send(marker)
        if served_by_one(lab, marker) == server:
            return response, marker
    raise AssertionError(f"{tries} requests through the load balancer, none answered by {server}: "
                         f"its servers are {lab.servers()}")


# --------------------------------------------------------------------------- shared state


def test_a_mesh_uploaded_through_one_replica_renders_on_the_other(lab: Topology) -> None:
    """The upload goes through the load balancer to one replica (its log, and that replica's access log, say
    which; the other replica's access log never sees it); a render of a scene using the mesh is then answered
    by the other replica, through the load balancer and straight at its own URL, and it serves the mesh's
    arrays. Each replica has its own data folder, so the mesh can only have come from the database."""
    lab.wait_until_in_service()
    marker = probe()
    upload = httpx.post(f"{lab.url}/api/meshes?{marker}", files={"file": ("tetra.obj", TETRA_OBJ)}, timeout=60)
    assert upload.status_code in (200, 201), upload.text
    mesh = upload.json()
    assert mesh["triangle_count"] == 4
    uploaded_on = served_by_one(lab, marker)
    render_on = other_than(lab, uploaded_on)
    assert f"POST /api/meshes?{marker}" in lab.replica(uploaded_on).log()
    assert f"/api/meshes?{marker}" not in lab.replica(render_on).log()

    def render(tag: str, angle: float) -> httpx.Response:
        # A new angle each time: a render the other replica has to draw, not one from a cache.
        scene = small_scene(objects=[{"mesh": {"asset": mesh["id"]}, "transform": [{"rotate": [angle, 1, 1, 0]}],
                                      "material": {"diffuse": [0.9, 0.4, 0.1, 1]}}])
        return httpx.post(f"{lab.url}/api/render?{tag}", json=scene, timeout=60)

    angles = iter(range(20, 360, 7))
    answers: list[httpx.Response] = []

    def send(tag: str) -> httpx.Response:
        response = render(tag, next(angles))
        answers.append(response)
        return response

    rendered, render_marker = through_lb_on(lab, render_on, send)
    for answer in answers:
        assert answer.status_code == 200, f"a render of the uploaded mesh: {answer.status_code} {answer.text}"
    assert f"POST /api/render?{render_marker}" in lab.replica(render_on).log()
    image = Image.open(io.BytesIO(rendered.content))
    background = image.getpixel((0, 0))
    assert any(image.getpixel((x, y)) != background for x in range(0, 64, 2) for y in range(0, 48, 2)), \
        "the render of the uploaded mesh drew nothing"

    other = lab.replica(render_on)
    arrays = httpx.get(f"{other.url}/api/meshes/{mesh['id']}", timeout=30)
    assert arrays.status_code == 200, arrays.text
    assert arrays.json()["triangle_count"] == 4 and arrays.json()["indices"]
    straight = httpx.post(f"{other.url}/api/render", json=small_scene(objects=[{"mesh": {"asset": mesh["id"]}}]),
                          timeout=60)
    assert straight.status_code == 200, straight.text


def test_a_stale_edit_through_the_other_replica_is_refused(lab: Topology) -> None:
    """Version 1 is edited through one replica (version 2); an edit that still starts from version 1, answered
    by the other replica, is a 409 naming version 2: the check is in the shared database, not in a replica."""
    lab.wait_until_in_service()
    slug = f"replicas-{uuid.uuid4().hex[:8]}"
    created = httpx.post(f"{lab.url}/api/presets", json=preset_body(slug, "first"), headers=auth(lab), timeout=30)
    assert created.status_code == 201, created.text
    assert created.json()["version"] == 1

    marker = probe()
    edited = httpx.patch(f"{lab.url}/api/presets/{slug}?{marker}", json={"version": 1, "title": "second"},
                         headers=auth(lab), timeout=30)
    assert edited.status_code == 200, edited.text
    assert edited.json()["version"] == 2
    edited_on = served_by_one(lab, marker)
    stale_on = other_than(lab, edited_on)

    stale_answers: list[httpx.Response] = []

    def stale(tag: str) -> httpx.Response:
        response = httpx.patch(f"{lab.url}/api/presets/{slug}?{tag}", json={"version": 1, "title": "stale"},
                               headers=auth(lab), timeout=30)
        stale_answers.append(response)
        return response

    refused, _ = through_lb_on(lab, stale_on, stale)
    for answer in stale_answers:  # whichever replica answered, the edit is stale
        assert answer.status_code == 409, answer.text
    assert refused.headers["X-Current-Version"] == "2"
    assert "2" in refused.json()["error"]["message"]
    straight = httpx.patch(f"{lab.replica(stale_on).url}/api/presets/{slug}", json={"version": 1, "title": "stale"},
                           headers=auth(lab), timeout=30)
    assert straight.status_code == 409, straight.text
    current = httpx.get(f"{lab.url}/api/presets/{slug}", timeout=30).json()
    assert (current["version"], current["title"]) == (2, "second")


# --------------------------------------------------------------------------- a replica that fails


def test_a_replica_that_stops_answering_its_health_check_is_taken_out(lab: Topology) -> None:
    """A replica frozen (SIGSTOP: it keeps its port, the kernel still accepts connections, nothing answers) fails
    its health checks and the load balancer stops sending it requests; thawed, it is taken back."""
    lab.wait_until_in_service()
    frozen = lab.replicas[1]
    assert frozen.process is not None
    os.killpg(frozen.process.pid, signal.SIGSTOP)
    try:
        deadline = time.monotonic() + 20  # 2 checks, each up to its 3 s timeout, a second apart
        while not lab.servers()[frozen.name].startswith("DOWN"):
            assert time.monotonic() < deadline, f"still in service after 20 s: {lab.servers()}"
            time.sleep(0.2)
        markers = [probe() for _ in range(6)]
        for marker in markers:
            response = httpx.get(f"{lab.url}/api/presets?{marker}", timeout=10)
            assert response.status_code == 200, response.text
        assert [served_by_one(lab, m) for m in markers] == [lab.replicas[0].name] * len(markers)
    finally:
        os.killpg(frozen.process.pid, signal.SIGCONT)
    lab.wait_until_in_service([frozen.name])


@dataclass
class Outcome:
    method: str
    started: float
    ended: float
    status: int | None  # None: no HTTP answer at all
    detail: str = ""


@dataclass
class Load:
    """Clients of the load balancer reading and writing presets until `stop` is set."""

    lab: Topology
    stop: threading.Event = field(default_factory=threading.Event)
    outcomes: list[Outcome] = field(default_factory=list)
    acknowledged: dict[str, tuple[int, str]] = field(default_factory=dict)  # slug -> (version, title) answered 2xx
    lock: threading.Lock = field(default_factory=threading.Lock)

    def record(self, method: str, started: float, response: httpx.Response | None, detail: str = "") -> None:
        with self.lock:
            self.outcomes.append(Outcome(method, started, time.monotonic(),
                                         None if response is None else response.status_code,
                                         detail or ("" if response is None else response.text[:200])))

    def call(self, client: httpx.Client, method: str, path: str, **kwargs: Any) -> httpx.Response | None:
        started = time.monotonic()
        try:
            response = client.request(method, path, **kwargs)
        except httpx.TransportError as exc:
            self.record(method, started, None, repr(exc))
            return None
        self.record(method, started, response)
        return response

    def reader(self) -> None:
        with httpx.Client(base_url=self.lab.url, timeout=30) as client:
            while not self.stop.is_set():
                self.call(client, "GET", "/api/presets")
                with self.lock:
                    slugs = list(self.acknowledged)[-3:]
                for slug in slugs:
                    self.call(client, "GET", f"/api/presets/{slug}")

    def writer(self, name: str) -> None:
        """Creates a preset, edits it twice; a write with no 2xx answer may or may not have been committed, so
        the writer moves on to a new preset rather than guess its version."""
        with httpx.Client(base_url=self.lab.url, timeout=30, headers=auth(self.lab)) as client:
            n = 0
            while not self.stop.is_set():
                n += 1
                slug = f"load-{name}-{n}"
                created = self.call(client, "POST", "/api/presets", json=preset_body(slug, f"{slug} v1"))
                if created is None or created.status_code != 201:
                    continue
                with self.lock:
                    self.acknowledged[slug] = (created.json()["version"], f"{slug} v1")
                for edit in (2, 3):
                    if self.stop.is_set():
                        break
                    version = self.acknowledged[slug][0]
                    edited = self.call(client, "PATCH", f"/api/presets/{slug}",
                                       json={"version": version, "title": f"{slug} v{edit}"})
                    if edited is None or edited.status_code != 200:
                        break
                    with self.lock:
                        self.acknowledged[slug] = (edited.json()["version"], f"{slug} v{edit}")


def test_a_replica_killed_under_load_loses_no_answered_write(lab: Topology) -> None:
    """Six clients (four reading, two writing presets) through the load balancer for about 8 s; replica 1 is
    killed with SIGKILL (it and its render worker, as an out-of-memory killer or `docker kill` would) 3 s in.

    What may fail, and why: only a request that replica 1 had already taken when it died (at most one per
    client, as each has one request at a time). A read it had taken is tried again on the survivor by the
    balancer (`retry-on empty-response`), unless its answer had begun: the balancer has passed part of the
    body on, so it cannot start again, and the client sees the body cut short (seen in CI: a preset list
    cut 0.02 s before the kill returned). A write is not tried again (it may have been committed), so the client gets
    a 502 for it, or (seen most often) its connection closed with no answer, which HTTP lets a client read as
    "try again if you know it is safe". Every request that starts after the kill connects to the survivor
    (a refused connection is retried elsewhere, and the dead replica is taken out at once): it succeeds.
    Every write answered 2xx is then in the database, at the version and with the title it was answered
    with."""
    lab.wait_until_in_service()
    victim = lab.replicas[0]
    load = Load(lab)
    threads = [threading.Thread(target=load.reader, daemon=True) for _ in range(4)]
    threads += [threading.Thread(target=load.writer, args=(f"w{i}",), daemon=True) for i in range(2)]
    for thread in threads:
        thread.start()
    try:
        time.sleep(3)
        with load.lock:
            before_kill = len(load.outcomes)
        killed_at = time.monotonic()
        lab.kill(0)
        killed_done = time.monotonic()
        time.sleep(5)
    finally:
        load.stop.set()
        for thread in threads:
            thread.join(timeout=60)
    assert before_kill > 20, f"the load had made only {before_kill} requests before the kill"

    failed = [o for o in load.outcomes if o.status is None or not 200 <= o.status < 300]
    after = [o for o in load.outcomes if o.started > killed_done]
    summary = (f"{len(load.outcomes)} requests ({len(after)} after the kill), {len(failed)} failed: "
               + "; ".join(f"{o.method} {o.status} at {o.started - killed_at:+.2f} s {o.detail[:80]}" for o in failed))
    assert len(failed) <= len(threads), summary
    for outcome in failed:
        # In flight at the kill: started before it was complete; a write, or a read whose answer it cut off
        # (a read it had not begun answering is retried)
        assert outcome.started <= killed_done and outcome.ended >= killed_at, summary
        if outcome.method == "GET":
            assert outcome.status is None and "without sending complete message body" in outcome.detail, summary
        else:
            assert outcome.method in ("POST", "PATCH"), summary
            assert outcome.status in (None, 502, 503, 504), summary
    assert sum(1 for o in after if o.method == "GET") > 20, summary
    assert sum(1 for o in after if o.method != "GET") > 5, summary
    assert lab.servers()[victim.name].startswith("DOWN"), lab.servers()

    # No answered write is lost: each is there, at its answered version or a later one, and that version
    # holds what was written.
    assert len(load.acknowledged) > 5, summary
    with httpx.Client(base_url=lab.url, timeout=30) as client:
        for slug, (version, title) in load.acknowledged.items():
            current = client.get(f"/api/presets/{slug}")
            assert current.status_code == 200, f"{slug}: answered 2xx at version {version}, now {current.text}"
            assert current.json()["version"] >= version
            kept = client.get(f"/api/presets/{slug}/versions/{version}")
            assert kept.status_code == 200, kept.text
            assert kept.json()["title"] == title

    # The replica comes back on its port and data folder, and the balancer sends it requests again.
    lab.restart(0)
    lab.wait_until_in_service()
    markers = [probe() for _ in range(4)]
    for marker in markers:
        assert httpx.get(f"{lab.url}/api/presets?{marker}", timeout=30).status_code == 200
    assert victim.name in {served_by_one(lab, m) for m in markers}
    print(summary)  # what failed and when, shown with `pytest -rP`

"""The service's limits, each refused with a 4xx that names it: hostile JSON, bodies per route, inline meshes,
large scenes parsed in a worker, per-client rates and jobs at once, wrong tokens, failures remembered, a
worker's memory limit, cancelled jobs, the security headers and what /api/health reports."""

from __future__ import annotations

import asyncio
import concurrent.futures
import json
import time
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from lightlab.api import create_app
from lightlab.api.cache import canonical_json
from lightlab.api.config import Settings
from lightlab.api.errors import ClientGoneError
from lightlab.api.jobs import FailureMemory, Jobs
from lightlab.api.limits import ClientLimiter, ClientLimitError
from lightlab.api.render_pool import JobCancelledError, RenderJob, RenderPool
from lightlab.jsontext import JsonTextError, loads, nesting_depth
from lightlab.scene import parse_scene
from support import small_scene

from .conftest import AUTH, SettingsFactory, assert_error, scene_bytes

DEEP = b'{"format": "lightlab-scene/1", "title": ' + b"[" * 1000 + b"]" * 1000 + b"}"
HUGE_INT = b'{"format": "lightlab-scene/1", "viewport": {"width": ' + b"7" * 5000 + b', "height": 4}}'


def slow_scene(pixels: int = 512) -> dict[str, Any]:
    """A scene the reference renderer takes a while over: three of the finest spheres, 783,360 triangles
    (within the default 1,000,000 a scene), about two seconds at 1024x1024 here."""
    return small_scene(viewport={"width": pixels, "height": pixels},
                       objects=[{"mesh": {"primitive": "sphere", "slices": 512, "stacks": 256},
                                 "transform": [{"translate": [0.3 * k - 0.3, 0, -k]}]} for k in range(3)])


def form(scene: bytes | str, image: bytes = b"") -> dict[str, Any]:
    return {"data": {"scene": scene if isinstance(scene, str) else scene.decode()},
            "files": {"image": ("image.png", image, "image/png")}}


# --------------------------------------------------------------------------- JSON text


def test_nesting_depth_ignores_brackets_inside_strings() -> None:
    assert nesting_depth(b'{"a": [1, {"b": "[[[[{{"}], "c": "\\"]]]\\\\"}') == 3
    assert nesting_depth(b"[" * 5 + b"]" * 5) == 5
    assert nesting_depth(b'"no containers"') == 0
    with pytest.raises(JsonTextError, match="nested 100000 levels deep; at most 64"):
        loads(b"[" * 100_000 + b"]" * 100_000)
    with pytest.raises(JsonTextError, match="more than 4300 digits"):
        loads(b"[" + b"1" * 4301 + b"]")


@pytest.fixture
def client(make_settings: SettingsFactory) -> Any:
    with TestClient(create_app(make_settings(render_workers=1))) as c:
        yield c


@pytest.mark.parametrize("body, words", [(DEEP, "nested 1001 levels deep"), (HUGE_INT, "more than 4300 digits")])
def test_hostile_json_is_400_on_every_json_route(client: TestClient, body: bytes, words: str) -> None:
    json_type = {"content-type": "application/json"}
    for path in ("/api/render", "/api/code"):
        assert_error(client.post(path, content=body, headers=json_type), 400, contains=words)
    assert_error(client.post("/api/compare", **form(body)), 400, path="scene", contains=words)
    # bodies FastAPI decodes itself: the decoder's own refusal, said
    for path in ("/api/presets", "/api/exercises"):
        error = assert_error(client.post(path, content=body, headers={**json_type, **AUTH}), 400)
        assert error["message"].startswith("the body is not valid JSON: "), error


# --------------------------------------------------------------------------- bodies and inline meshes


def test_each_route_has_its_body_limit(make_settings: SettingsFactory) -> None:
    settings = make_settings(max_body_bytes=4096, max_scene_bytes=16 * 1024, max_preset_bytes=32 * 1024)
    with TestClient(create_app(settings)) as client:
        scene = scene_bytes(small_scene(title="x" * 100)) + b" " * (17 * 1024)
        error = assert_error(client.post("/api/render", content=scene, headers={"content-type": "application/json"}),
                             413)
        assert "limit of 16384 bytes for /api/render" in error["message"]
        preset = json.dumps({"slug": "p", "title": "P", "scene": small_scene()}).encode() + b" " * (20 * 1024)
        created = client.post("/api/presets", content=preset, headers={"content-type": "application/json", **AUTH})
        assert created.status_code == 201, created.text  # under the preset limit, over the scene's
        assert_error(client.post("/api/presets", content=preset + b" " * (16 * 1024),
                                 headers={"content-type": "application/json", **AUTH}), 413)
        # without the token the body is not decoded past the default limit (FastAPI decodes before it checks)
        for headers in ({}, {"Authorization": "Bearer not-the-instructor-token"}):
            error = assert_error(client.post("/api/presets", content=preset,
                                             headers={"content-type": "application/json", **headers}), 413)
            assert "limit of 4096 bytes" in error["message"]
        assert_error(client.post("/api/instructor/check", content=b"x" * 5000, headers=AUTH), 413)


def test_an_inline_mesh_over_the_limit_is_refused_before_it_is_validated(make_settings: SettingsFactory) -> None:
    with TestClient(create_app(make_settings(max_inline_vertices=100, max_inline_triangles=50))) as client:
        positions = [[0, 0, 0]] * 101
        mesh = {"positions": positions, "normals": positions, "indices": [[0, 1, 2]]}
        scene = small_scene(objects=[{"mesh": {"primitive": "cube"}}, {"mesh": mesh}])
        assert_error(client.post("/api/render", json=scene), 422, path="objects[1].mesh.positions",
                     contains="101 positions; this server takes at most 100")
        mesh = {"positions": positions[:3], "normals": positions[:3], "indices": [[0, 1, 2]] * 51}
        assert_error(client.post("/api/render", json=small_scene(objects=[{"mesh": mesh}])), 422,
                     path="objects[0].mesh.indices", contains="51 triangles")


def test_a_large_scene_is_parsed_in_a_worker_with_the_same_answers(make_settings: SettingsFactory) -> None:
    with TestClient(create_app(make_settings(api_parse_bytes=1024))) as client:
        padding = {"description": "d" * 2000}
        pool = client.app.state.lightlab.pool  # type: ignore[attr-defined]
        ok = client.post("/api/render", json=small_scene(**padding))
        assert ok.status_code == 200 and ok.headers["content-type"] == "image/png"
        assert pool.stats()["completed"] == 2  # one job checked the scene, one drew it
        small = client.post("/api/render", json=small_scene())
        assert small.status_code == 200 and pool.stats()["completed"] == 3  # a small scene is checked here
        bad = small_scene(**padding, lights=[{"spot_cutoff": 95}])
        assert_error(client.post("/api/render", json=bad), 422, path="lights[0].spot_cutoff")
        assert_error(client.post("/api/compare", **form(json.dumps(bad))), 422, path="scene.lights[0].spot_cutoff")
        huge = small_scene(**padding, viewport={"width": 2000, "height": 2000})
        assert_error(client.post("/api/render", json=huge), 422, path="viewport", contains="more than this server")


# --------------------------------------------------------------------------- per client


def test_the_client_limiter_counts_rate_and_jobs_at_once() -> None:
    now = [0.0]
    limiter = ClientLimiter(per_minute=60, burst=2, concurrent=2, clock=lambda: now[0])
    first, second = limiter.admit("a"), limiter.admit("a")
    with pytest.raises(ClientLimitError, match="2 render jobs running or waiting"):
        limiter.admit("a")
    limiter.admit("b")()  # another client is not affected
    first()
    first()  # a second release of the same job counts nothing
    with pytest.raises(ClientLimitError, match="more than 60 render jobs a minute") as info:
        limiter.admit("a")  # a free slot, but no token left
    assert info.value.retry_after_s == 1
    now[0] += 1.0
    limiter.admit("a")()
    second()
    assert limiter.stats() == {"clients": 2, "running": 0, "refused": 2}


def test_a_client_over_its_limits_gets_429_and_cache_hits_stay_free(make_settings: SettingsFactory) -> None:
    settings = make_settings(client_jobs_per_minute=1, client_burst=2, client_concurrent_jobs=2)
    with TestClient(create_app(settings)) as client:
        first = client.post("/api/render", json=small_scene())
        assert first.status_code == 200
        for _ in range(3):
            assert client.post("/api/render", json=small_scene()).headers["X-Lightlab-Cache"] == "hit"
        assert client.post("/api/render", json=small_scene(title="two")).status_code == 200
        refused = client.post("/api/render", json=small_scene(title="three"))
        assert_error(refused, 429, contains="render jobs a minute")
        assert int(refused.headers["Retry-After"]) >= 1
        assert_error(client.post("/api/code", json=small_scene()), 429)
        assert client.get("/api/health").json()["clients"]["refused"] == 2


def test_wrong_tokens_are_slowed(make_settings: SettingsFactory) -> None:
    with TestClient(create_app(make_settings(auth_failures_allowed=3))) as client:
        wrong = {"Authorization": "Bearer not-the-token-at-all"}
        for _ in range(3):
            assert_error(client.get("/api/instructor/check", headers=wrong), 403)
        refused = client.get("/api/instructor/check", headers=wrong)
        assert_error(refused, 429, contains="too many wrong instructor tokens")
        assert int(refused.headers["Retry-After"]) >= 30
        assert client.get("/api/instructor/check", headers=AUTH).status_code == 429  # even the right one, meanwhile


# --------------------------------------------------------------------------- failures remembered


def test_a_render_over_the_time_limit_is_remembered(make_settings: SettingsFactory) -> None:
    with TestClient(create_app(make_settings(render_timeout_s=0.3, failure_cache_s=60))) as client:
        client.post("/api/render", json=small_scene())  # the worker is started: the time limit is the render's
        scene = slow_scene(1024)
        first = client.post("/api/render", json=scene)
        assert_error(first, 504, contains="time limit")
        started = time.monotonic()
        again = client.post("/api/render", json=scene)
        assert time.monotonic() - started < 1.0
        assert_error(again, 504, contains="it is not tried again")
        assert again.headers["X-Lightlab-Cache"] == "failure"
        assert client.post("/api/render", json=small_scene()).status_code == 200  # other scenes are drawn
        assert client.get("/api/health").json()["failures"] == {"entries": 1, "answered": 1}


def test_failure_memory_forgets_after_its_time() -> None:
    from lightlab.api.errors import ApiError

    now = [0.0]
    memory = FailureMemory(10, entries=2, clock=lambda: now[0])
    memory.remember("a", ApiError(504, "slow"))
    recalled = memory.recall("a")
    assert recalled is not None and recalled.status == 504 and recalled.headers["Retry-After"] == "10"
    now[0] = 10.5
    assert memory.recall("a") is None
    for key in "bcd":
        memory.remember(key, ApiError(503, "died"))
    assert memory.recall("b") is None and memory.recall("d") is not None  # at most 2 kept


# --------------------------------------------------------------------------- a worker's memory


def test_a_job_over_the_workers_memory_limit_is_422_and_the_worker_is_replaced(
        make_settings: SettingsFactory) -> None:
    # a worker holds about 400 MB of data once its libraries are loaded; this scene needs far more
    settings = make_settings(worker_memory_bytes=700 * 1024 * 1024, max_viewport_pixels=2048 * 2048,
                             render_timeout_s=60)
    with TestClient(create_app(settings)) as client:
        assert client.post("/api/render", json=small_scene()).status_code == 200
        big = small_scene(viewport={"width": 2048, "height": 2048},
                          objects=[{"mesh": {"primitive": "sphere", "slices": 512, "stacks": 512}}])
        error = assert_error(client.post("/api/render", json=big), 422,
                             contains="more memory than a render worker may use (700 MiB)")
        assert "too many triangles and pixels" in error["message"] and "smaller viewport" in error["message"]
        assert client.post("/api/render", json=small_scene(title="after")).status_code == 200
        assert client.app.state.lightlab.pool.stats()["failed"] == 1  # type: ignore[attr-defined]


# --------------------------------------------------------------------------- cancelled jobs


def test_a_cancelled_job_stops_its_worker_and_the_next_job_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    import lightlab.api.render_pool as render_pool

    monkeypatch.setattr(render_pool, "CANCEL_GRACE_S", 0.2)  # the running job has run longer than that
    pool = RenderPool(workers=1, queue=2, timeout_s=60, upload_dir=None)
    try:
        pool.submit(RenderJob(canonical_json(parse_scene(small_scene())), "reference")).result(timeout=120)
        running = pool.submit(RenderJob(canonical_json(parse_scene(slow_scene(1024))), "reference"))
        waiting = pool.submit(RenderJob(canonical_json(parse_scene(slow_scene(1000))), "reference"))
        time.sleep(0.5)
        pid = pool.worker_pids()[0]
        pool.cancel(waiting)
        pool.cancel(running)
        for future in (running, waiting):
            with pytest.raises((JobCancelledError, concurrent.futures.CancelledError)):
                future.result(timeout=10)
        done = pool.submit(RenderJob(canonical_json(parse_scene(small_scene())), "reference")).result(timeout=120)
        assert done.startswith(b"\x89PNG") and pool.worker_pids() != [pid]
        assert pool.stats()["cancelled"] == 2
    finally:
        pool.close()


def test_a_cancelled_job_that_is_nearly_done_is_let_finish() -> None:
    """A comparison takes a fraction of a second, a new worker seconds: within CANCEL_GRACE_S of its start a
    cancelled job finishes on its worker (its answer unread) instead of having the worker killed."""
    pool = RenderPool(workers=1, queue=2, timeout_s=60, upload_dir=None)
    try:
        job = RenderJob(canonical_json(parse_scene(small_scene())), "reference")
        pool.submit(job).result(timeout=120)
        pid = pool.worker_pids()
        future = pool.submit(RenderJob(canonical_json(parse_scene(small_scene(title="quick"))), "reference"))
        while not future.done():  # until a worker has taken it (a quick job may even be done by then)
            ticket = pool._tickets.get(future)
            if ticket is not None and ticket.worker is not None:
                break
            time.sleep(0.001)
        pool.cancel(future)
        assert future.result(timeout=10).startswith(b"\x89PNG")
        assert pool.worker_pids() == pid and pool.stats()["cancelled"] == 0
    finally:
        pool.close()


class GoneRequest:
    """What `Jobs._wait` asks of a request: a client that has already closed its connection."""

    client = None

    async def is_disconnected(self) -> bool:
        return True


def test_a_job_whose_client_left_is_cancelled_unless_another_waits(tmp_path: Path) -> None:
    from sqlalchemy.orm import sessionmaker

    from lightlab.api.cache import RenderCache
    from lightlab.api.meshstore import MeshStore
    from lightlab.api.scenes import ScenePolicy

    cancelled: list[Any] = []

    class Pool:
        def submit(self, job: Any) -> concurrent.futures.Future[Any]:
            return concurrent.futures.Future()

        def cancel(self, future: Any) -> None:
            cancelled.append(future)

    settings = Settings(data_dir=tmp_path, instructor_token="t" * 16)
    jobs = Jobs(pool=Pool(), cache=RenderCache(max_bytes=1 << 20, max_entries=8),  # type: ignore[arg-type]
                limiter=ClientLimiter(per_minute=60, burst=5, concurrent=5), failures=FailureMemory(60),
                meshes=MeshStore(tmp_path, sessionmaker()), policy=ScenePolicy.of(settings), api_parse_bytes=1024)

    async def main() -> None:
        with pytest.raises(ClientGoneError):
            await jobs.run(GoneRequest(), RenderJob("{}", "reference"))  # type: ignore[arg-type]
        assert len(cancelled) == 1
        _, shared, joined = jobs.cache.lookup_or_start("k", lambda: concurrent.futures.Future())
        assert shared is not None and not joined
        with pytest.raises(ClientGoneError):  # another request still waits for "k": not cancelled
            await jobs.cached(GoneRequest(), "k", RenderJob("{}", "reference"))  # type: ignore[arg-type]
        assert len(cancelled) == 1
        jobs.cache.leave("k")

    asyncio.run(main())
    assert jobs.limiter.stats()["running"] == 1  # the cancelled fake future never finished: still counted


# --------------------------------------------------------------------------- headers, names, health


def test_every_answer_has_the_security_headers(client: TestClient) -> None:
    for response in (client.get("/api/health"), client.get("/api/presets/nothing-here"), client.get("/"),
                     client.post("/api/render", content=b"[", headers={"content-type": "application/json"})):
        assert response.headers["X-Content-Type-Options"] == "nosniff"
        policy = response.headers["Content-Security-Policy"]
        assert "default-src 'self'" in policy and "script-src 'self';" in policy and "object-src 'none'" in policy
    docs = client.get("/docs").headers["Content-Security-Policy"]
    assert "https://cdn.jsdelivr.net" in docs and "'unsafe-inline'" in docs


def test_asset_names_are_matched_in_full(client: TestClient) -> None:
    for name in ("teapot\n", "../teapot", "teapot/"):
        scene = small_scene(objects=[{"mesh": {"asset": name}}])
        assert_error(client.post("/api/render", json=scene), 422, path="objects[0].mesh.asset")
    assert_error(client.get("/api/meshes/teapot%0A"), 404)
    teapot = client.get("/api/meshes/teapot")
    assert teapot.status_code == 200 and teapot.json()["triangle_count"] > 1000


def test_health_reports_every_limit(client: TestClient) -> None:
    health = client.get("/api/health").json()
    for name in ("max_body_bytes", "max_scene_bytes", "max_preset_bytes", "max_image_bytes", "max_upload_bytes",
                 "max_json_depth", "api_parse_bytes", "max_inline_vertices", "max_inline_triangles",
                 "max_upload_triangles", "upload_quota_bytes", "min_free_disk_bytes", "worker_memory_bytes",
                 "failure_cache_s", "render_cache_bytes", "mesh_cache_bytes", "worker_mesh_cache_bytes",
                 "client_jobs_per_minute", "client_burst", "client_concurrent_jobs", "auth_failures_allowed"):
        assert name in health["limits"], name
    assert health["caches"]["mesh_json"]["max_bytes"] == health["limits"]["mesh_cache_bytes"]


def test_the_docs_list_every_limit_with_its_default() -> None:
    import re

    docs = (Path(__file__).resolve().parents[2] / "docs" / "limits.md").read_text()
    rows = dict(re.findall(r"^\| `([a-z_]+)` \| ([^|]+?) \|", docs, flags=re.MULTILINE))
    defaults = Settings(instructor_token="t" * 16).limits()
    assert sorted(rows) == sorted(defaults)
    for name, value in defaults.items():
        shown = "(render_timeout_s)" if value is None else f"{value:g}" if isinstance(value, float) else str(value)
        assert rows[name].split(" (")[0] == shown.split(" (")[0] or rows[name] == shown, (name, rows[name], value)


def test_behind_a_trusted_load_balancer_the_client_is_the_address_it_forwarded_for() -> None:
    from lightlab.api.limits import ClientAddresses

    none = ClientAddresses([])
    assert none.of("10.0.0.9", ["1.2.3.4"]) == "10.0.0.9"  # no proxy trusted: the header is nobody's word
    lb = ClientAddresses(["127.0.0.1", "10.0.0.0/8"])
    assert lb.of("127.0.0.1", ["203.0.113.7"]) == "203.0.113.7"
    assert lb.of("10.1.2.3", ["1.1.1.1, 203.0.113.7, 10.0.0.5"]) == "203.0.113.7"  # the client wrote 1.1.1.1
    assert lb.of("10.1.2.3", ["198.51.100.1", "203.0.113.7"]) == "203.0.113.7"  # two headers: one list
    assert lb.of("198.51.100.2", ["203.0.113.7"]) == "198.51.100.2"  # not from a trusted proxy
    assert lb.of("127.0.0.1", []) == "127.0.0.1" and lb.of(None, []) == "unknown"


def test_the_per_client_limits_follow_the_forwarded_address(make_settings: SettingsFactory) -> None:
    settings = make_settings(trusted_proxies=["127.0.0.1"], auth_failures_allowed=2)
    wrong = {"Authorization": "Bearer not-the-token-at-all"}
    with TestClient(create_app(settings), client=("127.0.0.1", 40000)) as client:
        for _ in range(2):
            assert_error(client.get("/api/instructor/check", headers={**wrong, "X-Forwarded-For": "203.0.113.7"}),
                         403)
        assert_error(client.get("/api/instructor/check", headers={**wrong, "X-Forwarded-For": "203.0.113.7"}), 429)
        # another student behind the same balancer is not slowed by the first one's guesses
        assert client.get("/api/instructor/check", headers={**AUTH, "X-Forwarded-For": "203.0.113.8"}).status_code \
            == 200
    with pytest.raises(ValueError, match="not an address or a network"):
        make_settings(trusted_proxies=["lb.example"])

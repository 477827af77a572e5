"""The render pool: time limit (the worker is killed and replaced), saturation (503 + Retry-After), crashes."""

from __future__ import annotations

import contextlib
import os
import signal
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from lightlab.api.render_pool import (
    JobFailedError,
    JobTimeoutError,
    PoolSaturatedError,
    RenderJob,
    RenderPool,
    WorkerCrashedError,
)
from support import small_scene

from .conftest import assert_error

# About a second of work for the reference renderer: a finely divided plane filling the view.
SLOW_SCENE = small_scene(viewport={"width": 400, "height": 400},
                         objects=[{"mesh": {"primitive": "plane", "nx": 400, "nz": 400},
                                   "transform": [{"rotate": [70, 1, 0, 0]}]}])
LIMITS = {"max_viewport_pixels": 400 * 400, "max_scene_triangles": 400_000}


def test_a_render_over_the_time_limit_is_504_and_the_worker_is_replaced(
        make_client: Callable[..., TestClient]) -> None:
    client = make_client(render_timeout_s=0.2, **LIMITS)
    pool = client.app.state.lightlab.pool  # type: ignore[attr-defined]
    client.post("/api/render", json=small_scene(title="warm the worker up"))
    started = time.monotonic()
    assert_error(client.post("/api/render", json=SLOW_SCENE), 504, contains="time limit")
    assert time.monotonic() - started < 5
    assert pool.stats()["failed"] == 1
    response = client.post("/api/render", json=small_scene(title="after a timeout"))  # a fresh worker
    assert response.status_code == 200, response.text


def test_a_saturated_pool_answers_503_with_retry_after(make_client: Callable[..., TestClient]) -> None:
    client = make_client(render_workers=1, render_queue=0, **LIMITS)
    pool = client.app.state.lightlab.pool  # type: ignore[attr-defined]
    client.post("/api/render", json=small_scene(title="warm the worker up"))
    busy = pool.submit(RenderJob(_canonical(SLOW_SCENE), "reference"))
    response = client.post("/api/render", json=small_scene(title="one too many"))
    assert_error(response, 503, contains="busy")
    assert int(response.headers["retry-after"]) >= 1
    busy.result(timeout=60)
    assert client.post("/api/render", json=small_scene(title="free again")).status_code == 200


def test_a_job_waiting_too_long_for_a_worker_gets_503() -> None:
    pool = RenderPool(workers=1, queue=1, timeout_s=30, queue_timeout_s=0.05, upload_dir=None)
    try:
        pool.submit(RenderJob(_canonical(small_scene()), "reference")).result(timeout=60)  # started, warm
        running = pool.submit(RenderJob(_canonical(SLOW_SCENE), "reference"))
        waiting = pool.submit(RenderJob(_canonical(small_scene(title="waits")), "reference"))
        with pytest.raises(PoolSaturatedError, match=r"no render worker became free within 0\.05 s"):
            waiting.result(timeout=60)
        assert isinstance(running.result(timeout=60), bytes)
    finally:
        pool.close()


def test_a_crashed_worker_is_a_500_and_is_replaced(make_client: Callable[..., TestClient]) -> None:
    client = make_client(**LIMITS)
    pool = client.app.state.lightlab.pool  # type: ignore[attr-defined]
    client.post("/api/render", json=small_scene(title="warm the worker up"))
    future = pool.submit(RenderJob(_canonical(SLOW_SCENE), "reference"))
    deadline = time.monotonic() + 10
    while not pool._busy and time.monotonic() < deadline:
        time.sleep(0.01)
    (worker,) = list(pool._busy)
    os.kill(worker.process.pid, signal.SIGKILL)
    with pytest.raises(WorkerCrashedError, match="died"):
        future.result(timeout=30)
    assert client.post("/api/render", json=small_scene(title="after a crash")).status_code == 200


def test_job_errors_come_back_with_their_kind_and_path() -> None:
    pool = RenderPool(workers=1, queue=0, timeout_s=30, upload_dir=None)
    try:
        with pytest.raises(JobFailedError) as info:
            pool.submit(RenderJob('{"format": "lightlab-scene/1", "lights": [{"spot_cutoff": 91}]}',
                                  "reference")).result(timeout=60)
        assert (info.value.kind, info.value.path) == ("scene", "lights[0].spot_cutoff")
        with pytest.raises(JobFailedError) as info:
            scene = small_scene(objects=[{"mesh": {"asset": "no-such-mesh"}}])
            pool.submit(RenderJob(_canonical(scene), "reference")).result(timeout=60)
        assert (info.value.kind, info.value.path) == ("scene", "objects[0].mesh.asset")
    finally:
        pool.close()


def test_closed_pool_refuses_jobs() -> None:
    pool = RenderPool(workers=1, queue=0, timeout_s=30, upload_dir=None)
    pool.close()
    with pytest.raises(PoolSaturatedError, match="shutting down"):
        pool.submit(RenderJob(_canonical(small_scene()), "reference"))


def test_timeout_error_type() -> None:
    pool = RenderPool(workers=1, queue=0, timeout_s=0.05, upload_dir=None)
    with contextlib.suppress(JobTimeoutError):  # a slow machine: the first job may be over 50 ms too
        pool.submit(RenderJob(_canonical(small_scene()), "reference")).result(timeout=60)  # warm
    try:
        with pytest.raises(JobTimeoutError):
            pool.submit(RenderJob(_canonical(SLOW_SCENE), "reference")).result(timeout=60)
    finally:
        pool.close()


def _canonical(scene: dict[str, object]) -> str:
    from lightlab.api.cache import canonical_json
    from lightlab.scene import parse_scene

    return canonical_json(parse_scene(scene))


def test_an_app_whose_lifespan_runs_twice_still_renders(make_settings: Callable[..., object]) -> None:
    from lightlab.api import create_app

    app = create_app(make_settings())  # type: ignore[arg-type]
    for _ in range(2):
        with TestClient(app) as client:
            assert client.post("/api/render", json=small_scene()).status_code == 200


def test_uploads_do_not_accumulate_in_the_workers_mesh_cache(tmp_path: Path) -> None:
    from lightlab.api.render_pool import MeshJob, WorkerConfig, _JobRunner

    runner = _JobRunner(WorkerConfig(upload_dir=str(tmp_path / "meshes")))
    for k in range(5):
        data = f"v 0 0 0\nv 1 0 0\nv 0 1 {k + 1}\nf 1 2 3\n".encode()
        ident, vertices, triangles, created = runner.run(MeshJob(data, "obj", 1000))
        assert (vertices, triangles, created) == (3, 1, True)
        assert runner.run(MeshJob(data, "obj", 1000)) == (ident, 3, 1, False)  # stored before
    assert runner.library._cache == {}  # the rendering library never saw the uploads


def test_an_image_of_the_wrong_size_has_its_own_error_kind() -> None:
    import numpy as np

    from lightlab.api.render_pool import CompareJob
    from lightlab.compare import png_bytes

    pool = RenderPool(workers=1, queue=0, timeout_s=30, upload_dir=None)
    try:
        small = png_bytes(np.zeros((10, 10, 3), dtype=np.uint8))
        with pytest.raises(JobFailedError) as info:
            pool.submit(CompareJob(_canonical(small_scene()), small, "reference")).result(timeout=60)
        assert (info.value.kind, info.value.path) == ("image_size", "image")
        with pytest.raises(JobFailedError) as info:
            pool.submit(CompareJob(_canonical(small_scene()), b"not a png", "reference")).result(timeout=60)
        assert (info.value.kind, info.value.path) == ("image", "image")
    finally:
        pool.close()


def test_image_errors_of_the_pool_become_400_or_422() -> None:
    from lightlab.api.errors import ApiError
    from lightlab.api.jobs import pool_errors

    for kind, status in (("image_size", 422), ("image", 400)):
        with pytest.raises(ApiError) as info, pool_errors():
            raise JobFailedError(kind, "some words without the magic phrase", "image")
        assert info.value.status == status


def test_the_workers_decoded_meshes_are_bounded_in_bytes() -> None:
    from lightlab.api.render_pool import RenderJob, WorkerConfig, _JobRunner

    scene = _canonical(small_scene(objects=[{"mesh": {"asset": "teapot"}}]))
    kept = _JobRunner(WorkerConfig(upload_dir=None))
    kept.run(RenderJob(scene, "reference"))
    teapot = kept.library.cached_bytes()
    assert teapot > 100_000  # the teapot stays decoded for the next job
    bounded = _JobRunner(WorkerConfig(upload_dir=None, mesh_cache_bytes=teapot - 1))
    assert bounded.run(RenderJob(scene, "reference")).startswith(b"\x89PNG")
    assert bounded.library.cached_bytes() == 0  # over the budget: dropped after the job

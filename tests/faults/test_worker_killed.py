"""A render worker killed with SIGKILL in the middle of a job: that request gets a clear error, the pool
replaces the worker, and the requests after it are drawn as usual.

The job is made slow on purpose (a 1024 x 768 viewport, 16 finely tessellated spheres: seconds of the
reference renderer), the worker is found among the server's children (`multiprocessing`'s spawned
processes, not its resource tracker) and killed once it has spent CPU time on the job.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from typing import Any

import httpx

from support import small_scene

from .conftest import LabServer, alive, compare, cpu_seconds, error_of


def slow_scene() -> dict[str, Any]:
    objects = [{"mesh": {"primitive": "sphere", "slices": 256, "stacks": 64},
                "transform": [{"translate": [(i % 4) * 0.4 - 0.6, (i // 4) * 0.4 - 0.6, 0]}]} for i in range(16)]
    return small_scene(viewport={"width": 1024, "height": 768}, objects=objects,
                       lights=[{"position": [1, 2, 3, 0]}, {"position": [0, 2, 3, 1]}])


def test_a_worker_killed_mid_job_gives_a_clear_error_and_is_replaced(render_lab: LabServer,
                                                                     rendered_png: bytes) -> None:
    base = render_lab.url
    render_lab.wait_for_workers(1)
    [worker] = render_lab.workers_pids()
    spent = cpu_seconds(worker)

    answer: dict[str, httpx.Response] = {}
    request = threading.Thread(target=lambda: answer.setdefault(
        "killed", httpx.post(f"{base}/api/render", json=slow_scene(), timeout=120)))
    request.start()
    deadline = time.monotonic() + 30
    while cpu_seconds(worker) < spent + 0.3:  # busy on the job, some way in
        assert request.is_alive(), answer["killed"].text  # the job must not finish before the kill
        assert time.monotonic() < deadline, "the worker never started the job"
        time.sleep(0.02)
    os.kill(worker, signal.SIGKILL)
    request.join(timeout=120)
    assert not request.is_alive()

    response = answer["killed"]
    error = error_of(response, 503)  # docs/limits.md: 503 with Retry-After
    assert int(response.headers["Retry-After"]) > 0
    assert "died" in error["message"], error

    # later requests succeed, on a new worker
    after = httpx.post(f"{base}/api/render", json=small_scene(title="after the kill"), timeout=120)
    assert after.status_code == 200 and after.headers["content-type"] == "image/png", after.text
    compared = compare(base, rendered_png)
    assert compared.status_code == 200 and compared.json()["agree"] is True, compared.text
    assert not alive(worker)
    replaced = render_lab.workers_pids()
    assert replaced and worker not in replaced, replaced
    assert render_lab.health()["render_pool"]["running_workers"] == 1
    assert "Traceback" not in render_lab.log(), render_lab.log()

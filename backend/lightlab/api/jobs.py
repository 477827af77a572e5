"""How a request hands work to the render pool: per-client limits, failures remembered, clients that leave.

Every route that needs a worker goes through `Jobs`:
- `run(request, job)` for work that is never shared (a comparison, an upload, a program);
- `cached(request, key, job)` for a PNG kept by the render cache: one render per key at a time, the
  requests asking meanwhile join it, and a failure (time limit, memory limit, a crashed worker) is
  remembered for `failure_cache_s`, so that the same scene sent again and again costs nothing;
- `prepare(request, body, ...)` for a scene body: parsed here when small, in a worker when large.

A job counts against its client's limits (`limits.ClientLimiter`) only when it is handed to the pool.
While a request waits, its connection is watched: when the client has gone and nobody else waits for
that job, the job is cancelled (one still queued never runs, a running one has its worker stopped).
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import logging
import re
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from starlette.concurrency import run_in_threadpool
from starlette.requests import Request

from .cache import RenderCache
from .errors import ApiError, ClientGoneError
from .limits import ClientAddresses, ClientLimiter, ClientLimitError
from .meshstore import MeshStore
from .render_pool import (
    CodeJob,
    CompareJob,
    FeedbackJob,
    Job,
    JobCancelledError,
    JobFailedError,
    JobTimeoutError,
    MeshJsonJob,
    PoolSaturatedError,
    PrepareJob,
    RenderJob,
    RenderPool,
    WorkerCrashedError,
)
from .scenes import PreparedScene, ScenePolicy, prepare

log = logging.getLogger("lightlab.api")

DISCONNECT_POLL_S = 0.25
REMEMBERED_KINDS = ("timeout", "crash", "memory")  # what goes wrong again when the same job runs again


@contextmanager
def pool_errors(*, scene_prefix: str = "", asset_status: int = 422) -> Iterator[None]:
    """The pool's failures as API errors: 503 + Retry-After when saturated or a worker died, 504 over the
    time limit, 429 past the client's limits, 4xx for the job's own errors."""
    try:
        yield
    except ClientLimitError as exc:
        raise ApiError(429, exc.message, headers={"Retry-After": str(exc.retry_after_s)}) from None
    except PoolSaturatedError as exc:
        raise ApiError(503, str(exc), headers={"Retry-After": str(exc.retry_after_s)}) from None
    except JobTimeoutError as exc:
        raise ApiError(504, f"{exc}; try a smaller viewport or fewer triangles", failure="timeout") from None
    except WorkerCrashedError as exc:
        log.error("render worker crashed: %s", exc)
        raise ApiError(503, f"{exc}: try again", headers={"Retry-After": "1"},
                       failure="crash" if exc.by_the_job else None) from None
    except JobFailedError as exc:
        raise _job_error(exc, scene_prefix, asset_status) from None


def _job_error(exc: JobFailedError, scene_prefix: str, asset_status: int) -> ApiError:
    def at(path: str) -> str:
        return f"{path}: {exc.message}" if path else exc.message

    if exc.kind == "scene":
        path = ".".join(p for p in (scene_prefix, exc.path) if p)
        return ApiError(422, at(path), path)
    if exc.kind == "api":
        return ApiError(exc.status, exc.message, exc.path)
    if exc.kind in ("asset", "mesh_limit"):
        return ApiError(asset_status, exc.message)
    if exc.kind == "upload_quota":
        return ApiError(507, exc.message)
    if exc.kind == "memory":
        # The reference's memory grows with the triangles and the pixels, and is bounded in the
        # fragments (it covers in chunks; BENCHMARKS.md, the cost curve).
        return ApiError(422, f"{scene_prefix + ': ' if scene_prefix else ''}{exc.message}: the frame has too many "
                             "triangles and pixels for it (about 0.6 KiB a triangle and 250 bytes a pixel); try a "
                             "smaller viewport or fewer triangles", scene_prefix or None, failure="memory")
    if exc.kind == "renderer":
        return ApiError(501, exc.message)
    if exc.kind == "code":
        return ApiError(422, at(exc.path), exc.path)
    if exc.kind in ("image", "image_size"):
        return ApiError(422 if exc.kind == "image_size" else 400, at(exc.path), exc.path)
    log.error("a render job failed with a bug:\n%s", exc.message)
    return ApiError(500, "internal error in a render job (the traceback is in the server log)")


@dataclass(frozen=True)
class _Remembered:
    status: int
    message: str
    path: str | None
    headers: dict[str, str]
    until: float


class FailureMemory:
    """Failed jobs by key, for `seconds`; at most `entries` of them (the oldest forgotten first)."""

    def __init__(self, seconds: float, entries: int = 1024, clock: Callable[[], float] = time.monotonic) -> None:
        self.seconds = seconds
        self.entries = entries
        self.clock = clock
        self._items: OrderedDict[str, _Remembered] = OrderedDict()
        self._lock = threading.Lock()
        self.answered = 0

    def remember(self, key: str, error: ApiError) -> None:
        if self.seconds <= 0:
            return
        with self._lock:
            self._items[key] = _Remembered(error.status, error.message, error.path, dict(error.headers),
                                           self.clock() + self.seconds)
            self._items.move_to_end(key)
            while len(self._items) > self.entries:
                self._items.popitem(last=False)

    def recall(self, key: str) -> ApiError | None:
        """The remembered error (with `X-Lightlab-Cache: failure`), or None."""
        with self._lock:
            item = self._items.get(key)
            if item is None:
                return None
            left = item.until - self.clock()
            if left <= 0:
                del self._items[key]
                return None
            self.answered += 1
        headers = {**item.headers, "X-Lightlab-Cache": "failure"}
        if item.status in (503, 504):
            headers["Retry-After"] = str(max(1, int(left + 0.999)))
        message = f"{item.message} (this scene failed so less than {self.seconds:g} s ago; it is not tried again " \
                  "before then)"
        return ApiError(item.status, message, item.path, headers=headers)

    def stats(self) -> dict[str, int]:
        with self._lock:
            return {"entries": len(self._items), "answered": self.answered}


def _nothing() -> None:
    pass


_UPLOAD_ID = re.compile(rb"[0-9a-f]{64}")


def uploads_named(job: Job) -> list[str]:
    """The upload ids a job's scenes (or its mesh) may name: every 64-hex string of their JSON text (one in a
    title too: looking it up finds nothing, which is harmless)."""
    texts: list[str | bytes] = []
    if isinstance(job, RenderJob | CompareJob | CodeJob):
        texts.append(job.scene_json)
    elif isinstance(job, FeedbackJob):
        texts += [job.target_json, job.student_json]
    elif isinstance(job, PrepareJob):
        texts.append(job.data)
    elif isinstance(job, MeshJsonJob):
        texts.append(job.name)
    found: list[str] = []
    for text in texts:
        raw = text.encode() if isinstance(text, str) else text
        found += [match.decode() for match in _UPLOAD_ID.findall(raw)]
    return list(dict.fromkeys(found))


def client_of(request: Request) -> str:
    """The client a request counts against (`limits.ClientAddresses`): its peer address, or the address a
    trusted load balancer says it forwarded for."""
    peer = request.client.host if request.client else None
    state = getattr(getattr(request, "app", None), "state", None)
    addresses = getattr(getattr(state, "lightlab", None), "clients", None)
    if not isinstance(addresses, ClientAddresses):
        return peer or "unknown"
    return addresses.of(peer, request.headers.getlist("x-forwarded-for"))


class Jobs:
    def __init__(self, *, pool: RenderPool, cache: RenderCache, limiter: ClientLimiter, failures: FailureMemory,
                 meshes: MeshStore, policy: ScenePolicy, api_parse_bytes: int) -> None:
        self.pool = pool
        self.cache = cache
        self.limiter = limiter
        self.failures = failures
        self.meshes = meshes
        self.policy = policy
        self.api_parse_bytes = api_parse_bytes

    # ------------------------------------------------------------------ starting a job

    def start(self, request: Request, job: Job, *, exempt: bool = False) -> concurrent.futures.Future[Any]:
        """Hand `job` to the pool, counted against its client (unless `exempt`); raises ClientLimitError
        or PoolSaturatedError at once when it cannot."""
        release: Callable[[], None] = _nothing if exempt else self.limiter.admit(client_of(request))
        try:
            future = self.pool.submit(job)
        except BaseException:
            release()
            raise
        future.add_done_callback(lambda _: release())
        return future

    async def run(self, request: Request, job: Job, *, scene_prefix: str = "", asset_status: int = 422,
                  remember: str | None = None) -> Any:
        """Run `job` and answer its value; every failure is an ApiError (see `pool_errors`). With
        `remember`, a failure of a kind that would happen again is remembered under that key."""
        if remember is not None:
            recalled = self.failures.recall(remember)
            if recalled is not None:
                raise recalled
        await self._uploads_here(job)
        try:
            with pool_errors(scene_prefix=scene_prefix, asset_status=asset_status):
                future = self.start(request, job)
                return await self._wait(request, future, lambda: self.pool.cancel(future))
        except ApiError as error:
            if remember is not None and error.failure in REMEMBERED_KINDS:
                self.failures.remember(remember, error)
            raise

    async def cached(self, request: Request, key: str, job: Job, *, scene_prefix: str = "",
                     exempt: bool = False) -> tuple[bytes, bool]:
        """The cache's PNG for `key`, or the one `job` makes (shared with every request asking meanwhile):
        answers (png, hit) where `hit` means no new work was started for this request."""
        recalled = self.failures.recall(key)
        if recalled is not None:
            raise recalled
        if not self.cache.has(key):
            await self._uploads_here(job)
        try:
            with pool_errors(scene_prefix=scene_prefix):
                value, future, joined = self.cache.lookup_or_start(key, lambda: self.start(request, job,
                                                                                            exempt=exempt))
                if value is not None:
                    return value, True
                assert future is not None
                try:
                    result = await self._wait(request, future, lambda: self._leave(key, future))
                except ClientGoneError:
                    raise
                except BaseException:
                    self.cache.leave(key)
                    raise
                self.cache.leave(key)
                assert isinstance(result, bytes)
                return result, joined
        except ApiError as error:
            if error.failure in REMEMBERED_KINDS:
                self.failures.remember(key, error)
            raise

    async def _uploads_here(self, job: Job) -> None:
        """The uploads the job names, in this replica's folder (copied from the shared store if need be)."""
        idents = uploads_named(job)
        if idents:
            await run_in_threadpool(self.meshes.ensure_local, idents)

    def _leave(self, key: str, future: concurrent.futures.Future[Any]) -> None:
        if self.cache.leave(key):  # the last one waiting for it
            self.pool.cancel(future)

    async def _wait(self, request: Request, future: concurrent.futures.Future[Any],
                    on_gone: Callable[[], None]) -> Any:
        """The job's value; if the client goes away first, `on_gone()` and ClientGoneError."""
        waiter = asyncio.shield(asyncio.wrap_future(future))  # never cancel the job for one waiter
        while True:
            done, _ = await asyncio.wait({waiter}, timeout=DISCONNECT_POLL_S)
            if done:
                try:
                    return waiter.result()
                except JobCancelledError:
                    raise ClientGoneError() from None
            if await request.is_disconnected():
                waiter.cancel()  # the shield's outer future only: its inner one's end is then retrieved, unlogged
                on_gone()
                raise ClientGoneError()

    # ------------------------------------------------------------------ scenes

    async def prepare(self, request: Request, body: str | bytes, *, renderer: str, prefix: str = "") -> PreparedScene:
        """The scene checked and made canonical: here when it is small, else in a render worker."""
        data = body.encode("utf-8", "surrogatepass") if isinstance(body, str) else body
        if len(data) <= self.api_parse_bytes:
            return await run_in_threadpool(prepare, data, renderer=renderer, policy=self.policy,
                                           triangles_of=self.meshes.triangles, prefix=prefix)
        canonical, triangles, width, height = await self.run(request, PrepareJob(data, renderer, self.policy,
                                                                                 prefix), scene_prefix=prefix)
        return PreparedScene(canonical, triangles, width, height)

    def stats(self) -> dict[str, Any]:
        return {"clients": self.limiter.stats(), "failures": self.failures.stats()}

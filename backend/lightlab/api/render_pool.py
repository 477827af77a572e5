"""The render pool: a bounded set of worker processes that render, compare and load meshes.

The CPU-heavy work of the service (the reference renderer, Mesa through OSMesa, the comparison,
trimesh parsing an uploaded file) never runs on the event loop, nor in the server's process:
each job goes to one of `workers` processes, so a job over its time limit can be stopped (its
worker is killed and replaced), a crash in a native library takes down one worker and not the
service, and every worker has its own OSMesa context.

Admission is bounded: at most `workers` jobs run and `queue` more wait; a job beyond that is
refused at once with `PoolSaturatedError` (the service answers 503 with Retry-After), and so is a
job that waited longer than `queue_timeout_s` (by default the time limit) for a worker. Jobs are
plain picklable values; a worker answers a value, or one of the errors the routes expect (an
invalid scene, an unreadable mesh file), or a bug report whose traceback the server logs.

Each worker may allocate at most `memory_bytes` (RLIMIT_DATA): a job past it fails with the kind
`memory` and its worker is replaced, and a worker that dies (killed, or a native library that
aborts) fails its job with `WorkerCrashedError` and is replaced before the next job. A job can be
cancelled (its client went away): one still waiting never runs, one running has its worker killed.

Workers start with the `spawn` method (no fork of a threaded server) and, unless `prestart`,
only when the first job needs one.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import logging
import math
import multiprocessing
import multiprocessing.connection
import os
import re
import signal
import threading
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..compare import MIN_MATCHING, TOLERANCE
from ..renderers.allocator import keep_freed_memory

log = logging.getLogger("lightlab.render_pool")

START_TIMEOUT_S = 120.0  # a worker importing numpy, trimesh and PyOpenGL on a slow machine
# A cancelled job that has run this long is stopped at once; a younger one gets until then to finish: a
# comparison (about 0.2 s) costs less to finish than a new worker (a few seconds of imports) costs to start.
CANCEL_GRACE_S = 2.0


# --------------------------------------------------------------------------- jobs


@dataclass(frozen=True)
class RenderJob:
    """Draw a scene: answers the PNG bytes."""

    scene_json: str
    renderer: str


@dataclass(frozen=True)
class CompareJob:
    """Compare an image with the scene drawn by `renderer`: answers (figures dict, heatmap PNG bytes).

    `tolerance` and `min_matching` are the lab's rule (compare.py) unless an exercise loosens them.
    """

    scene_json: str
    image_png: bytes
    renderer: str
    tolerance: int = TOLERANCE
    min_matching: float = MIN_MATCHING


@dataclass(frozen=True)
class FeedbackJob:
    """Explain why a student's image differs from an exercise's target
    (`lightlab.exercises.feedback.explain`): answers its `Feedback.to_dict()`."""

    target_json: str
    student_json: str
    image_png: bytes
    unlocked: tuple[str, ...]


@dataclass(frozen=True)
class PrepareJob:
    """Parse and check a scene too large to parse in the server (`lightlab.api.scenes.prepare`): answers
    (canonical JSON, triangles, width, height), or an `api` error with its status and path."""

    data: bytes
    renderer: str
    policy: Any  # lightlab.api.scenes.ScenePolicy (not imported here: the pool knows no scene code)
    prefix: str = ""


@dataclass(frozen=True)
class MeshJob:
    """Parse, check and store an uploaded mesh file in the replica's folder: answers (id, vertex_count,
    triangle_count, created). The folder is a cache of the database's uploads: past `quota_bytes` its
    oldest files are removed first."""

    data: bytes
    file_type: str
    max_triangles: int
    quota_bytes: int | None = None
    min_free_bytes: int = 0


@dataclass(frozen=True)
class MeshJsonJob:
    """A stored or shipped mesh as the gzip of its JSON (`lightlab.api.meshstore.mesh_json`)."""

    name: str


@dataclass(frozen=True)
class CodeJob:
    """Write the C program of a scene: answers (text, numbers, folds) as plain tuples."""

    scene_json: str


@dataclass(frozen=True)
class ReadCodeJob:
    """Read a C program in the lab's subset back into a scene: answers the scene's canonical JSON."""

    text: str


Job = RenderJob | CompareJob | MeshJob | MeshJsonJob | CodeJob | ReadCodeJob | FeedbackJob | PrepareJob


# --------------------------------------------------------------------------- errors


class PoolError(Exception):
    """A job that did not give an answer."""


class PoolSaturatedError(PoolError):
    def __init__(self, retry_after_s: int, message: str) -> None:
        super().__init__(message)
        self.retry_after_s = retry_after_s


class JobTimeoutError(PoolError):
    pass


class WorkerCrashedError(PoolError):
    """A worker that died (or never started); `signal` is the one that ended it, when one did."""

    def __init__(self, message: str, signum: int | None = None) -> None:
        super().__init__(message)
        self.signal = signum

    @property
    def by_the_job(self) -> bool:
        """Whether the job itself most likely killed it (a native library's crash or abort), so that
        running it again would kill another worker; SIGKILL and SIGTERM come from outside."""
        return self.signal in (signal.SIGSEGV, signal.SIGABRT, signal.SIGBUS, signal.SIGFPE, signal.SIGILL)


class JobCancelledError(PoolError):
    """The job was cancelled (its client went away) before it gave an answer."""


class JobFailedError(Exception):
    """The job's own error, from the worker: `kind` is scene | asset | mesh_limit | upload_quota | renderer |
    image | image_size | code | memory | api | bug.

    `image` is an unreadable image (400), `image_size` one that is not of the viewport's size (422),
    `memory` a job that needed more than the worker's memory limit, `api` an error the service answers
    as it is (`status`, from `PrepareJob`).
    """

    def __init__(self, kind: str, message: str, path: str = "", status: int = 0) -> None:
        super().__init__(message)
        self.kind = kind
        self.message = message
        self.path = path
        self.status = status


# --------------------------------------------------------------------------- the worker process


@dataclass(frozen=True)
class WorkerConfig:
    upload_dir: str | None
    shipped_dir: str | None = None
    mesh_cache_bytes: int = 256 * 1024 * 1024
    memory_bytes: int = 0  # 0: no limit


def _limit_memory(memory_bytes: int) -> None:
    """RLIMIT_DATA counts the heap and every private writable mapping (numpy's arrays, Mesa's buffers):
    an allocation past it fails, as MemoryError in Python, instead of the machine swapping."""
    if memory_bytes <= 0:
        return
    import resource

    _, hard = resource.getrlimit(resource.RLIMIT_DATA)
    limit = memory_bytes if hard == resource.RLIM_INFINITY else min(memory_bytes, hard)
    resource.setrlimit(resource.RLIMIT_DATA, (limit, hard))


def _worker_main(conn: multiprocessing.connection.Connection, config: WorkerConfig) -> None:
    """The loop of one worker process: receive a job, answer ("ok", value) or
    ("error", kind, message, path, status)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C stops the server, which stops its workers
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # the pool is the parallelism; no thread pool per worker
    keep_freed_memory()  # frame after frame: freed temporaries stay for the next (renderers/allocator.py)
    runner = _JobRunner(config)
    # The limit counts all the worker holds, its libraries too (about 400 MB once numpy, trimesh and Mesa
    # are loaded by the first jobs), so it is set once, before any job.
    _limit_memory(config.memory_bytes)
    conn.send(("ready", os.getpid()))
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return  # the server went away
        if job is None:
            return
        try:
            reply: tuple[Any, ...] = ("ok", runner.run(job))
        except JobFailedError as exc:
            reply = ("error", exc.kind, exc.message, exc.path, exc.status)
        except MemoryError:
            runner.forget_meshes()
            limit = f" ({config.memory_bytes // (1024 * 1024)} MiB)" if config.memory_bytes else ""
            reply = ("error", "memory", f"it needs more memory than a render worker may use{limit}", "", 0)
        except Exception:
            reply = ("error", "bug", traceback.format_exc(), "", 0)
        try:
            conn.send(reply)
        except (EOFError, OSError):
            return


class _JobRunner:
    """What a worker does with each kind of job (imports the renderers once, in the worker)."""

    def __init__(self, config: WorkerConfig) -> None:
        from ..meshes import AssetLibrary

        self.config = config
        self._library_type = AssetLibrary
        self.library = self._new_library()

    def _new_library(self) -> Any:
        kwargs: dict[str, Any] = {"upload_dir": Path(self.config.upload_dir) if self.config.upload_dir else None}
        if self.config.shipped_dir:
            kwargs["shipped_dir"] = Path(self.config.shipped_dir)
        return self._library_type(**kwargs)

    def forget_meshes(self) -> None:
        self.library = self._new_library()

    def _bound_meshes(self) -> None:
        """The library's decoded meshes stay under `mesh_cache_bytes`: past it they are all dropped
        (a scene's meshes are loaded again by the next job that needs them)."""
        if self.library.cached_bytes() > self.config.mesh_cache_bytes:
            self.forget_meshes()

    def run(self, job: Job) -> Any:
        try:
            return self._run(job)
        finally:
            self._bound_meshes()

    def _run(self, job: Job) -> Any:
        if isinstance(job, RenderJob):
            return self.render(job)
        if isinstance(job, PrepareJob):
            return self.prepare(job)
        if isinstance(job, MeshJsonJob):
            return self.mesh_json(job)
        if isinstance(job, CompareJob):
            return self.compare(job)
        if isinstance(job, MeshJob):
            return self.store_mesh(job)
        if isinstance(job, CodeJob):
            return self.write_code(job)
        if isinstance(job, ReadCodeJob):
            return self.read_code(job)
        if isinstance(job, FeedbackJob):
            return self.explain(job)
        raise TypeError(f"unknown job {type(job).__name__}")

    def _scene(self, scene_json: str) -> Any:
        from ..scene import SceneError, parse_scene

        try:
            return parse_scene(scene_json)
        except SceneError as exc:
            raise JobFailedError("scene", exc.message, exc.path) from None

    def prepare(self, job: PrepareJob) -> tuple[str, int, int, int]:
        from ..meshes import AssetError
        from .errors import ApiError
        from .scenes import prepare

        def triangles(name: str) -> int:
            try:
                return int(self.library.resolve(name).triangle_count)
            except AssetError:
                raise
            except Exception as exc:  # a damaged store, read by an older library: said, not a bug
                raise AssetError(f"the mesh {name!r} cannot be read ({type(exc).__name__})") from None

        try:
            prepared = prepare(job.data, renderer=job.renderer, policy=job.policy, triangles_of=triangles,
                               prefix=job.prefix)
        except ApiError as exc:
            raise JobFailedError("api", exc.message, exc.path or "", exc.status) from None
        return prepared.canonical, prepared.triangles, prepared.width, prepared.height

    def mesh_json(self, job: MeshJsonJob) -> bytes:
        import gzip

        from ..meshes import AssetError
        from .meshstore import mesh_json

        try:
            mesh = self._new_library().resolve(job.name)  # not kept: the server caches the answer
        except AssetError as exc:
            raise JobFailedError("asset", str(exc)) from None
        return gzip.compress(mesh_json(job.name, mesh), compresslevel=6, mtime=0)

    def render(self, job: RenderJob) -> bytes:
        from ..compare import png_bytes
        from ..renderers import RendererUnavailable, render_image
        from ..scene import SceneError

        scene = self._scene(job.scene_json)
        try:
            image = render_image(scene, job.renderer, self.library)
        except SceneError as exc:
            raise JobFailedError("scene", exc.message, exc.path) from None
        except RendererUnavailable as exc:
            raise JobFailedError("renderer", str(exc)) from None
        return png_bytes(image)

    def write_code(self, job: CodeJob) -> tuple[str, list[tuple[int, int, int, str]], list[tuple[int, int, str]]]:
        from ..code import write_program
        from ..scene import SceneError

        scene = self._scene(job.scene_json)
        try:
            program = write_program(scene, self.library)
        except SceneError as exc:
            raise JobFailedError("scene", exc.message, exc.path) from None
        return (program.text, [(n.line, n.start, n.end, n.path) for n in program.numbers],
                [(f.first, f.last, f.label) for f in program.folds])

    def read_code(self, job: ReadCodeJob) -> str:
        from ..code import CodeError, read_program
        from ..jsontext import decoder_refusal
        from ..scene import SceneError, parse_scene
        from .cache import canonical_json

        try:
            data = read_program(job.text)
        except CodeError as exc:
            raise JobFailedError("code", exc.detail, f"line {exc.line}" if exc.line else "") from None
        except (ValueError, RecursionError) as exc:  # Python's own limits on numbers and nesting
            if decoder_refusal(exc) is None:
                raise
            found = re.search(r"\d{4301,}", job.text)
            line = job.text.count("\n", 0, found.start()) + 1 if found else 0
            raise JobFailedError("code", "a number has more digits than the reader takes (4300)" if found else
                                 "the program's expressions nest too deeply", f"line {line}" if line else "") from None
        try:
            return canonical_json(parse_scene(data))
        except SceneError as exc:
            raise JobFailedError("scene", f"what the program sets is not a valid scene: {exc.message}",
                                 exc.path) from None

    def compare(self, job: CompareJob) -> tuple[dict[str, Any], bytes]:
        from ..compare import ImageSizeMismatchError, heatmap, png_bytes, read_png
        from ..renderers import RendererUnavailable, compare_to_scene
        from ..scene import SceneError

        scene = self._scene(job.scene_json)
        try:
            other = read_png(job.image_png)
        except Exception as exc:  # PIL's many decode errors
            raise JobFailedError("image", f"not a readable PNG ({exc})", "image") from None
        try:
            compared = compare_to_scene(scene, other, job.renderer, self.library, tolerance=job.tolerance,
                                        min_matching=job.min_matching)
        except SceneError as exc:
            raise JobFailedError("scene", exc.message, exc.path) from None
        except RendererUnavailable as exc:
            raise JobFailedError("renderer", str(exc)) from None
        except ImageSizeMismatchError as exc:  # the route checks the size first: a second guard
            raise JobFailedError("image_size", f"{exc} (the scene's viewport, then the image)", "image") from None
        return compared.comparison.to_dict(), png_bytes(heatmap(compared.drawn.image, compared.maps, job.tolerance))

    def explain(self, job: FeedbackJob) -> dict[str, Any]:
        from ..compare import read_png
        from ..exercises.feedback import explain
        from ..scene import SceneError

        target, student = self._scene(job.target_json), self._scene(job.student_json)
        try:
            image = read_png(job.image_png)
        except Exception as exc:  # PIL's many decode errors
            raise JobFailedError("image", f"not a readable PNG ({exc})", "image") from None
        try:
            feedback = explain(target, student, image, job.unlocked)
        except SceneError as exc:
            raise JobFailedError("scene", exc.message, exc.path) from None
        answer = feedback.to_dict()
        assert isinstance(answer, dict)
        return answer

    def store_mesh(self, job: MeshJob) -> tuple[str, int, int, bool]:
        from ..meshes import AssetError
        from ..meshes.assets import MeshTooLargeError, UploadQuotaError, content_id

        # A throwaway library: an upload is parsed once and stored, and its mesh must not stay in the
        # cache of the library that renders.
        library = self._new_library()
        ident = content_id(job.data)
        upload_dir = Path(self.config.upload_dir) if self.config.upload_dir else None
        if upload_dir is not None and (upload_dir / f"{ident}.npz").exists():
            try:
                mesh = library.resolve(ident)
                return ident, mesh.vertex_count, mesh.triangle_count, False
            except AssetError:
                pass  # a damaged store: this upload replaces it
        try:
            stored_id, stored = library.store_upload(job.data, job.file_type, job.max_triangles,
                                                     quota_bytes=job.quota_bytes, min_free_bytes=job.min_free_bytes)
        except MeshTooLargeError as exc:
            raise JobFailedError("mesh_limit", str(exc)) from None
        except UploadQuotaError as exc:
            raise JobFailedError("upload_quota", str(exc)) from None
        except AssetError as exc:
            raise JobFailedError("asset", str(exc)) from None
        return stored_id, stored.vertex_count, stored.triangle_count, True


# --------------------------------------------------------------------------- the server's side


class _Worker:
    """One worker process and the server's end of its pipe; used by one job at a time."""

    def __init__(self, config: WorkerConfig) -> None:
        ctx = multiprocessing.get_context("spawn")
        self.conn, child = ctx.Pipe(duplex=True)
        self.process = ctx.Process(target=_worker_main, args=(child, config), daemon=True,
                                   name="lightlab-render-worker")
        self.process.start()
        child.close()
        self.ready = False

    def wait_ready(self, timeout_s: float) -> None:
        if self.ready:
            return
        try:
            if not self.conn.poll(timeout_s):
                raise WorkerCrashedError(f"a render worker did not start within {timeout_s:.0f} s")
            message = self.conn.recv()
        except (EOFError, OSError):
            self.process.join(5.0)
            raise WorkerCrashedError(f"a render worker failed to start (exit code {self.process.exitcode})") from None
        if not (isinstance(message, tuple) and message[:1] == ("ready",)):
            raise WorkerCrashedError(f"a render worker said {message!r} instead of ready")
        self.ready = True

    def call(self, job: Job, timeout_s: float) -> Any:
        self.wait_ready(START_TIMEOUT_S)
        try:
            self.conn.send(job)
            if not self.conn.poll(timeout_s):
                raise JobTimeoutError(f"the job took longer than the time limit of {timeout_s:g} s")
            reply = self.conn.recv()
        except (EOFError, OSError, BrokenPipeError):
            self.process.join(1.0)
            code = self.process.exitcode
            how = f"signal {-code}" if code is not None and code < 0 else f"exit code {code}"
            raise WorkerCrashedError(f"the render worker died while it worked on this ({how}); a new one takes "
                                     "its place", -code if code is not None and code < 0 else None) from None
        if reply[0] == "ok":
            return reply[1]
        _, kind, message, path, status = reply
        raise JobFailedError(kind, message, path, status)

    def stop(self, *, kill: bool) -> None:
        if not kill and self.process.is_alive():
            with contextlib.suppress(OSError):
                self.conn.send(None)
            self.process.join(2.0)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(2.0)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(2.0)
        self.conn.close()


class _Ticket:
    """What `cancel` needs of a submitted job: whether it was cancelled, and the worker running it."""

    def __init__(self) -> None:
        self.cancelled = False
        self.worker: _Worker | None = None
        self.started = 0.0  # time.monotonic() when its worker took it


class RenderPool:
    """At most `workers` jobs at once, `queue` more waiting; see the module docstring."""

    def __init__(self, *, workers: int, queue: int, timeout_s: float, upload_dir: Path | None,
                 shipped_dir: Path | None = None, queue_timeout_s: float | None = None,
                 memory_bytes: int = 0, mesh_cache_bytes: int = 256 * 1024 * 1024) -> None:
        self.workers = workers
        self.capacity = workers + queue
        self.timeout_s = timeout_s
        self.queue_timeout_s = timeout_s if queue_timeout_s is None else queue_timeout_s
        self.config = WorkerConfig(upload_dir=str(upload_dir) if upload_dir else None,
                                   shipped_dir=str(shipped_dir) if shipped_dir else None,
                                   mesh_cache_bytes=mesh_cache_bytes, memory_bytes=memory_bytes)
        self._lock = threading.Lock()
        self._slots = threading.BoundedSemaphore(workers)
        self._idle: list[_Worker] = []
        self._busy: set[_Worker] = set()
        self._tickets: dict[concurrent.futures.Future[Any], _Ticket] = {}
        self._pending = 0
        self._closed = False
        self._mean_job_s = 1.0  # moving average of job times, for Retry-After
        self._executor = self._new_executor()
        self.completed = 0
        self.failed = 0
        self.cancelled = 0
        self.crashed = 0

    # ------------------------------------------------------------------ public

    def submit(self, job: Job) -> concurrent.futures.Future[Any]:
        """Queue `job`; raises `PoolSaturatedError` at once when `workers + queue` jobs are already in."""
        with self._lock:
            if self._closed:
                raise PoolSaturatedError(5, "the server is shutting down")
            if self._pending >= self.capacity:
                raise PoolSaturatedError(self._retry_after(), f"the render pool is busy ({self._pending} jobs running "
                                    "or waiting); try again shortly")
            self._pending += 1
        ticket = _Ticket()
        try:
            future = self._executor.submit(self._run, job, ticket)
        except RuntimeError:  # the executor was shut down in between
            with self._lock:
                self._pending -= 1
            raise PoolSaturatedError(5, "the server is shutting down") from None
        with self._lock:
            self._tickets[future] = ticket
        future.add_done_callback(self._done)
        return future

    async def run(self, job: Job) -> Any:
        """`submit` and wait without blocking the event loop; a cancelled waiter does not cancel the job."""
        return await asyncio.shield(asyncio.wrap_future(self.submit(job)))

    def cancel(self, future: concurrent.futures.Future[Any]) -> None:
        """Stop a job nobody waits for any more: one not started never runs; a running one has its worker
        killed (and replaced by the next job) once it has run `CANCEL_GRACE_S`, unless it is done by then.
        A job stopped so fails with `JobCancelledError`."""
        if future.cancel():
            return
        with self._lock:
            ticket = self._tickets.get(future)
            if ticket is None:
                return  # already done
            ticket.cancelled = True
            worker, left = ticket.worker, CANCEL_GRACE_S - (time.monotonic() - ticket.started)
        if worker is None:
            return  # still waiting for a worker: it leaves the queue by itself
        if left <= 0:
            self._stop_if_running(future, worker)
        else:
            timer = threading.Timer(left, self._stop_if_running, (future, worker))
            timer.daemon = True
            timer.start()

    def _stop_if_running(self, future: concurrent.futures.Future[Any], worker: _Worker) -> None:
        with self._lock:
            ticket = self._tickets.get(future)
            running = ticket is not None and ticket.worker is worker and not future.done()
        if running and worker.process.is_alive():
            with contextlib.suppress(OSError):
                worker.process.kill()

    def warm_up(self) -> None:
        """Start the workers now, in the background, so the first job does not wait for one."""
        def start() -> None:
            with self._lock:
                missing = self.workers - len(self._idle) - len(self._busy)
            for _ in range(max(missing, 0)):
                try:
                    worker = _Worker(self.config)
                    worker.wait_ready(START_TIMEOUT_S)
                except Exception:
                    log.exception("a render worker failed to start")
                    return
                with self._lock:
                    if self._closed or len(self._idle) + len(self._busy) >= self.workers:
                        worker.stop(kill=False)
                        return
                    self._idle.append(worker)

        threading.Thread(target=start, name="lightlab-render-warmup", daemon=True).start()

    def worker_pids(self) -> list[int]:
        with self._lock:
            workers = [*self._idle, *self._busy]
        return sorted(w.process.pid for w in workers if w.process.pid is not None)

    def stats(self) -> dict[str, Any]:
        with self._lock:
            return {"workers": self.workers, "capacity": self.capacity, "pending": self._pending,
                    "running_workers": len(self._idle) + len(self._busy), "completed": self.completed,
                    "failed": self.failed, "cancelled": self.cancelled, "crashed": self.crashed,
                    "timeout_s": self.timeout_s, "memory_bytes": self.config.memory_bytes}

    def open(self) -> None:
        """Take jobs again after `close` (an app whose lifespan runs more than once)."""
        with self._lock:
            if self._closed:
                self._executor = self._new_executor()
                self._slots = threading.BoundedSemaphore(self.workers)
                self._closed = False

    def close(self) -> None:
        """Stop every worker; jobs still running are killed, and new ones refused until `open`."""
        with self._lock:
            self._closed = True
            idle, busy = list(self._idle), list(self._busy)
            self._idle.clear()
        for worker in idle:
            worker.stop(kill=False)
        for worker in busy:
            worker.stop(kill=True)
        self._executor.shutdown(wait=False, cancel_futures=True)

    # ------------------------------------------------------------------ inside

    def _new_executor(self) -> concurrent.futures.ThreadPoolExecutor:
        return concurrent.futures.ThreadPoolExecutor(max_workers=self.capacity, thread_name_prefix="lightlab-render")

    def _retry_after(self) -> int:
        waiting = max(self._pending - self.workers + 1, 1)
        return max(1, min(60, math.ceil(self._mean_job_s * waiting / self.workers)))

    def _done(self, future: concurrent.futures.Future[Any]) -> None:
        with self._lock:
            self._pending -= 1
            self._tickets.pop(future, None)
            if future.cancelled() or isinstance(future.exception(), JobCancelledError):
                self.cancelled += 1

    def _take_worker(self) -> _Worker:
        with self._lock:
            worker = self._idle.pop() if self._idle else None
        if worker is None or not worker.process.is_alive():
            if worker is not None:
                worker.stop(kill=True)
            worker = _Worker(self.config)
        with self._lock:
            self._busy.add(worker)
        return worker

    def _give_back(self, worker: _Worker, healthy: bool) -> None:
        with self._lock:
            self._busy.discard(worker)
            keep = healthy and not self._closed
            if keep:
                self._idle.append(worker)
        if not keep:
            worker.stop(kill=True)

    def _wait_for_slot(self, ticket: _Ticket) -> None:
        """A free worker slot, in short waits so that a cancelled job leaves the queue at once."""
        deadline = time.monotonic() + self.queue_timeout_s
        while not self._slots.acquire(timeout=min(0.25, max(deadline - time.monotonic(), 0.0))):
            if ticket.cancelled:
                raise JobCancelledError("the job was cancelled while it waited for a worker")
            if time.monotonic() >= deadline:
                raise PoolSaturatedError(self._retry_after(), "no render worker became free within "
                                         f"{self.queue_timeout_s:g} s; try again shortly")

    def _run(self, job: Job, ticket: _Ticket) -> Any:
        waited = time.monotonic()
        self._wait_for_slot(ticket)
        try:
            if self._closed:
                raise PoolSaturatedError(5, "the server is shutting down")
            if ticket.cancelled:
                raise JobCancelledError("the job was cancelled before it started")
            worker = self._take_worker()
            with self._lock:
                ticket.worker, ticket.started = worker, time.monotonic()
            healthy = False
            started = time.monotonic()
            try:
                result = worker.call(job, self.timeout_s)
                healthy = True
                return result
            except JobFailedError as exc:
                healthy = exc.kind not in ("bug", "memory")  # a worker that ran out of memory starts afresh
                raise
            except WorkerCrashedError:
                if ticket.cancelled:
                    raise JobCancelledError("the job was cancelled while it ran; its worker was stopped") from None
                with self._lock:
                    self.crashed += 1
                raise
            finally:
                self._give_back(worker, healthy)
                elapsed = time.monotonic() - started
                with self._lock:
                    self._mean_job_s = 0.8 * self._mean_job_s + 0.2 * elapsed
                    if healthy:
                        self.completed += 1
                    else:
                        self.failed += 1
                log.debug("job %s: waited %.3f s, ran %.3f s", type(job).__name__, started - waited, elapsed)
        finally:
            self._slots.release()

"""The render pool's failures as API errors (shared by the routes that use the pool)."""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager

from ..errors import ApiError
from ..render_pool import JobFailedError, JobTimeoutError, PoolSaturatedError, WorkerCrashedError

log = logging.getLogger("lightlab.api")


@contextmanager
def pool_errors(*, scene_prefix: str = "", asset_status: int = 422) -> Iterator[None]:
    """503 + Retry-After when saturated, 504 over the time limit, 4xx for the job's own errors."""
    try:
        yield
    except PoolSaturatedError as exc:
        raise ApiError(503, str(exc), headers={"Retry-After": str(exc.retry_after_s)}) from None
    except JobTimeoutError as exc:
        raise ApiError(504, f"{exc}; try a smaller viewport or fewer triangles") from None
    except WorkerCrashedError as exc:
        log.error("render worker crashed: %s", exc)
        raise ApiError(500, f"internal error: {exc}") from None
    except JobFailedError as exc:
        if exc.kind == "scene":
            path = ".".join(p for p in (scene_prefix, exc.path) if p)
            raise ApiError(422, f"{path}: {exc.message}" if path else exc.message, path) from None
        if exc.kind in ("asset", "mesh_limit"):
            raise ApiError(asset_status, exc.message) from None
        if exc.kind == "renderer":
            raise ApiError(501, exc.message) from None
        if exc.kind == "code":
            raise ApiError(422, f"{exc.path}: {exc.message}" if exc.path else exc.message, exc.path) from None
        if exc.kind in ("image", "image_size"):
            status = 422 if exc.kind == "image_size" else 400
            raise ApiError(status, f"{exc.path}: {exc.message}" if exc.path else exc.message, exc.path) from None
        log.error("a render job failed with a bug:\n%s", exc.message)
        raise ApiError(500, "internal error in a render job (the traceback is in the server log)") from None

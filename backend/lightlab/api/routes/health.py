"""`GET /api/health`: is the service up, and what it has (database, lessons, pool, cache, limits)."""

from __future__ import annotations

from fastapi import APIRouter

from ... import __version__
from ...renderers import PBR_RENDERERS, RENDERERS
from ..deps import StateDep
from ..schemas import Health

router = APIRouter(tags=["health"])


@router.get("/health", summary="Service status", response_model=Health)
def health(state: StateDep) -> Health:
    s = state.settings
    unavailable = dict(state.unavailable_renderers)
    return Health(
        status="ok",
        version=__version__,
        database=state.engine.dialect.name,
        database_revision=state.database_revision,
        lessons=len(state.lessons.lessons),
        lesson_errors=[f"{name}: {why}" for name, why in state.lessons.errors],
        renderers=[name for name in RENDERERS if name not in unavailable],
        draw_renderers=[name for name in RENDERERS + PBR_RENDERERS if name not in unavailable],
        unavailable_renderers=unavailable,
        render_pool=state.pool.stats(),
        render_cache=state.cache.stats(),
        caches={"mesh_json": state.meshes.json_cache.stats()},
        clients=state.jobs.limiter.stats(),
        failures=state.jobs.failures.stats(),
        limits=s.limits(),
    )

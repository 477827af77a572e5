"""The lab's web service (FastAPI): renders, presets, meshes and comparisons, and the browser app at `/`.

`create_app(settings)` builds one application: it runs the database migrations, loads and
validates the lesson presets and sets up the render pool and cache. `lightlab serve` runs it with
uvicorn. Routes live in `routes/` (one router per resource), their dependencies in `deps.py`, the
settings in `config.py`, and every error answers the one JSON shape of `errors.py`.
"""

from __future__ import annotations

import hmac
import logging
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from typing import Any

from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware
from fastapi.openapi.utils import get_openapi
from starlette.types import Scope

from .. import __version__
from ..db import crud
from ..db.session import make_engine, session_factory, upgrade
from ..meshes import AssetLibrary
from ..presets import load_lessons
from ..renderers import unavailable_renderers
from ..scene import Scene
from .cache import RenderCache
from .config import Settings
from .database import install_database_handlers
from .deps import AppState
from .errors import DESCRIPTIONS, BodyLimitMiddleware, CatchAllMiddleware, ErrorResponse, install_handlers
from .frontend import install_frontend
from .headers import SecurityHeadersMiddleware
from .jobs import FailureMemory, Jobs
from .limits import ClientAddresses, ClientLimiter
from .meshstore import MeshStore
from .render_pool import RenderPool
from .routes import code, compare, course, exercises, health, instructor, meshes, presets, render, thumbnails
from .scenes import ScenePolicy
from .tokens import AuthFailures, resolve_instructor_token

log = logging.getLogger("lightlab.api")

DESCRIPTION = """\
The Lighting Lab service: draws scenes of the lab's format (`docs/scene-format.md` in the repository) with the
`reference` and `opengl` renderers (and `pyrender`, physically based, for then and now), keeps the
lessons in the course's order and the instructors' presets, keeps exercises and their attempts and
checks a student's image against an exercise's target with feedback, stores uploaded meshes and
compares an image of a scene with the server's render of it.

Every error is `{"error": {"status", "message", "path"?}}`; `path` names the bad value (for a scene,
the JSON path of the first one). Writes to presets and exercises, an exercise's whole content
(its target scene) and its attempts need `Authorization: Bearer <instructor token>`.
"""

FORM_OVERHEAD = 64 * 1024  # multipart boundaries, part headers and small fields around a form's large parts


def body_limits(settings: Settings, token: str) -> dict[str, int | Callable[[Scope], int]]:
    """The body limit of each route that takes more than `max_body_bytes` (path patterns, matched in full).

    A preset or exercise write is decoded (by FastAPI) before its route checks the token, so its large
    limit is for requests that carry the right token: anyone else's body is held to `max_body_bytes`.
    """
    scene, image = settings.max_scene_bytes, settings.max_image_bytes
    expected = f"Bearer {token}".encode()

    def writes(scope: Scope) -> int:
        given = next((value for name, value in scope.get("headers", []) if name == b"authorization"), b"")
        return settings.max_preset_bytes if hmac.compare_digest(given, expected) else settings.max_body_bytes

    return {
        r"/api/render": scene,
        r"/api/code(/read)?": scene,
        r"/api/compare": scene + image + FORM_OVERHEAD,
        r"/api/exercises/[^/]+/check": scene + image + FORM_OVERHEAD,
        r"/api/(presets|exercises)(/.*)?": writes,
        r"/api/meshes": settings.max_upload_bytes + FORM_OVERHEAD,
    }


def create_app(settings: Settings | None = None) -> FastAPI:
    """One application; the database is migrated and the lessons are loaded before this returns."""
    settings = settings or Settings()
    settings.data_dir.mkdir(parents=True, exist_ok=True)
    # Never the value itself in a log: a generated token is kept in a file of mode 0600, named here.
    token, token_file = resolve_instructor_token(settings.instructor_token, settings.data_dir)
    if token_file is not None:
        log.warning("no instructor token given: the one kept in %s is used (set LIGHTLAB_INSTRUCTOR_TOKEN or "
                    "--token-file to choose one)", token_file)

    engine = make_engine(settings.sqlalchemy_url)
    revision = upgrade(engine)
    log.info("database %s at revision %s", engine.url.render_as_string(hide_password=True), revision)
    sessions = session_factory(engine)
    mesh_store = MeshStore(settings.upload_dir, sessions, json_cache_bytes=settings.mesh_cache_bytes,
                           quota_bytes=settings.upload_quota_bytes)
    lessons = load_lessons(settings.lessons_dir, assets=AssetLibrary(upload_dir=settings.upload_dir))
    pool = RenderPool(workers=settings.render_workers, queue=settings.render_queue,
                      timeout_s=settings.render_timeout_s, upload_dir=settings.upload_dir,
                      queue_timeout_s=settings.render_queue_timeout_s, memory_bytes=settings.worker_memory_bytes,
                      mesh_cache_bytes=settings.worker_mesh_cache_bytes)
    cache = RenderCache(max_bytes=settings.render_cache_bytes, max_entries=settings.render_cache_entries)
    jobs = Jobs(pool=pool, cache=cache, meshes=mesh_store, policy=ScenePolicy.of(settings),
                api_parse_bytes=settings.api_parse_bytes, failures=FailureMemory(settings.failure_cache_s),
                limiter=ClientLimiter(per_minute=settings.client_jobs_per_minute, burst=settings.client_burst,
                                      concurrent=settings.client_concurrent_jobs))
    state = AppState(settings=settings, instructor_token=token, token_file=token_file, engine=engine,
                     sessions=sessions, database_revision=revision, lessons=lessons, pool=pool,
                     cache=cache, meshes=mesh_store, jobs=jobs,
                     auth_failures=AuthFailures(allowed=settings.auth_failures_allowed),
                     unavailable_renderers=unavailable_renderers(),
                     clients=ClientAddresses(settings.trusted_proxies))
    for name, reason in state.unavailable_renderers.items():
        log.warning("the %s renderer cannot run here: %s", name, reason)

    adopted = mesh_store.adopt_local()
    if adopted:
        log.info("%d uploaded meshes of %s saved in the database, which every replica shares", adopted,
                 settings.upload_dir)
    with state.sessions() as session:
        shadowed = [p.slug for p in crud.list_presets(session) if p.slug in lessons.lessons]
    if shadowed:
        log.warning("instructor presets hidden by lesson presets of the same slug (rename them): %s",
                    ", ".join(shadowed))

    @asynccontextmanager
    async def lifespan(_: FastAPI) -> AsyncIterator[None]:
        pool.open()
        if settings.render_prestart:
            pool.warm_up()
        try:
            yield
        finally:
            pool.close()
            engine.dispose()

    # redirect_slashes off: a path that matches no route is a 404, never a redirect to a path built from
    # the request's own (an encoded "../" would come back decoded in the Location)
    app = FastAPI(title="Lighting Lab", version=__version__, description=DESCRIPTION, lifespan=lifespan,
                  redirect_slashes=False,
                  responses={500: {"model": ErrorResponse, "description": "A bug (logged with an incident id)"}})
    app.state.lightlab = state
    install_handlers(app)
    install_database_handlers(app)
    for module in (render, code, presets, thumbnails, instructor, course, meshes, compare, exercises, health):
        app.include_router(module.router, prefix="/api")
    install_frontend(app, settings.frontend_dir)

    # Outermost last: CORS and security headers reach every answer, the 500s and 413s included.
    app.add_middleware(BodyLimitMiddleware, default=settings.max_body_bytes, limits=body_limits(settings, token))
    app.add_middleware(CatchAllMiddleware)
    app.add_middleware(SecurityHeadersMiddleware, frame_ancestors=settings.frame_ancestors)
    if settings.cors_origins:
        app.add_middleware(CORSMiddleware, allow_origins=settings.cors_origins, allow_credentials=False,
                           allow_methods=["GET", "POST", "PATCH", "DELETE"],
                           allow_headers=["Authorization", "Content-Type", "If-None-Match"],
                           expose_headers=["ETag", "Retry-After", "Location", "X-Lightlab-Cache",
                                           "X-Current-Version"])
    app.openapi = lambda: _openapi(app)  # type: ignore[method-assign]
    return app


def _openapi(app: FastAPI) -> dict[str, Any]:
    """FastAPI's document, with the scene format's schema (and its parts) among the components."""
    if app.openapi_schema:
        return app.openapi_schema
    doc = get_openapi(title=app.title, version=app.version, description=app.description, routes=app.routes)
    components = doc.setdefault("components", {}).setdefault("schemas", {})
    scene = Scene.model_json_schema(ref_template="#/components/schemas/{model}")
    for name, schema in scene.pop("$defs", {}).items():
        if name in components:
            raise RuntimeError(f"the scene format's schema {name!r} clashes with the API's")
        components[name] = schema
    components["Scene"] = scene
    # FastAPI's own 422 shape is never answered: every error is an ErrorResponse.
    for operations in doc.get("paths", {}).values():
        for operation in operations.values():
            response = operation.get("responses", {}).get("422")
            if response and "HTTPValidationError" in str(response.get("content")):
                operation["responses"]["422"] = {
                    "description": DESCRIPTIONS[422],
                    "content": {"application/json": {"schema": {"$ref": "#/components/schemas/ErrorResponse"}}},
                }
    for name in ("HTTPValidationError", "ValidationError"):
        components.pop(name, None)
    app.openapi_schema = doc
    return doc


__all__ = ["Settings", "create_app"]

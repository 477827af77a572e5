"""The service's settings (pydantic-settings): command-line options, `LIGHTLAB_*` variables, `DATABASE_URL`.

Every limit the service enforces is here, with the default it has when nothing is said. Each
field reads the variable `LIGHTLAB_<NAME>` (for example `LIGHTLAB_MAX_VIEWPORT_PIXELS=262144`);
the database also reads plain `DATABASE_URL`, as hosting platforms and docker-compose set it.
"""

from __future__ import annotations

import ipaddress
from pathlib import Path
from typing import Annotated

from pydantic import AliasChoices, Field, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

from .. import jsontext
from ..db.session import normalize_url
from ..presets import LESSONS_DIR
from ..resources import package_path

PACKAGED_FRONTEND = ("web",)
"""Where a wheel carries the built browser app inside the package (setup.py copies frontend/dist there)."""
KiB = 1024
MiB = 1024 * KiB
GiB = 1024 * MiB


def default_frontend_dir() -> Path:
    """The browser app the installed package carries (a wheel built after `npm run build`), else the
    checkout's `frontend/dist` seen from the working directory (its root, where `lightlab serve` runs)."""
    packaged = package_path(*PACKAGED_FRONTEND)
    if (packaged / "index.html").is_file():
        return packaged
    return (Path("frontend") / "dist").resolve()


class Settings(BaseSettings):
    """What `create_app` needs to know; `lightlab serve` fills it from its options."""

    model_config = SettingsConfigDict(env_prefix="LIGHTLAB_", extra="ignore", frozen=True)

    # ------------------------------------------------------------ where things live
    data_dir: Path = Field(default=Path("data"), description="the SQLite file and uploaded meshes live here")
    database_url: str | None = Field(
        default=None,
        validation_alias=AliasChoices("LIGHTLAB_DATABASE_URL", "DATABASE_URL", "database_url"),
        description="SQLAlchemy URL (postgresql://user:pass@host/db); default: SQLite in data_dir",
    )
    frontend_dir: Path = Field(default_factory=lambda: default_frontend_dir(), description="the built frontend, "
                               "served at / (default: the one the installed package carries, else frontend/dist "
                               "under the working directory, where `npm run build` writes it in a checkout)")
    lessons_dir: Path = Field(default=LESSONS_DIR, description="the lesson presets, one JSON file each")

    # ------------------------------------------------------------ access
    instructor_token: str | None = Field(default=None, min_length=16,
                                         description="the bearer token instructors write presets with (at least "
                                                     "16 characters; none: one is generated into data_dir)")
    cors_origins: Annotated[list[str], NoDecode] = Field(
        default_factory=list, description="origins allowed by CORS (comma-separated in the environment); none: off"
    )
    trusted_proxies: Annotated[list[str], NoDecode] = Field(
        default_factory=list, description="addresses or networks (CIDR) of the load balancers in front of the lab "
        "(comma-separated in the environment): a request from one of them is counted against the rightmost "
        "address of its X-Forwarded-For that is not one of them; none: the peer address is the client")
    frame_ancestors: str = Field(default="*", description="who may show the lab in a frame (the CSP "
                                 "frame-ancestors of its pages; `*` lets any site embed an exercise, 'self' none)")

    # ------------------------------------------------------------ request bodies
    max_body_bytes: int = Field(default=64 * KiB, ge=1024, description="the body of a request with no limit of its "
                                "own below")
    max_scene_bytes: int = Field(default=1 * MiB, ge=1024, description="a scene: the body of /api/render and "
                                 "/api/code, the scene field of /api/compare and of an exercise check")
    max_preset_bytes: int = Field(default=2 * MiB, ge=1024, description="the body of a preset or exercise write "
                                  "that carries the instructor token (without it: max_body_bytes)")
    max_image_bytes: int = Field(default=8 * MiB, ge=1024, description="a PNG sent to /api/compare or to an "
                                 "exercise check")
    max_upload_bytes: int = Field(default=16 * MiB, ge=1024, description="a mesh file uploaded to /api/meshes")
    max_json_depth: int = Field(default=jsontext.MAX_DEPTH, ge=8, le=200, description="nesting of arrays and "
                                "objects in any JSON body")
    api_parse_bytes: int = Field(default=64 * KiB, ge=0, description="scenes larger than this are parsed and "
                                 "checked in a render worker, under its time and memory limits, not in the server")

    # ------------------------------------------------------------ what one scene may hold
    max_viewport_pixels: int = Field(default=1024 * 1024, ge=1, description="viewport width x height of a render")
    max_scene_triangles: int = Field(default=1_000_000, ge=1, description="triangles of all objects of a scene")
    max_inline_vertices: int = Field(default=16_384, ge=3, description="positions of one inline mesh")
    max_inline_triangles: int = Field(default=32_768, ge=1, description="triangles of one inline mesh")

    # ------------------------------------------------------------ uploaded meshes
    max_upload_triangles: int = Field(default=500_000, ge=1, description="triangles in one uploaded mesh, every "
                                      "instance of a GLB's scene graph counted before it is flattened")
    upload_quota_bytes: int = Field(default=1024 * MiB, ge=0, description="the stored uploads together; past it the "
                                    "oldest upload no preset or exercise uses is removed first (507 when none is)")
    min_free_disk_bytes: int = Field(default=256 * MiB, ge=0, description="an upload is refused (507) when it "
                                     "would leave less free space than this where uploads are stored")
    upload_dir_override: Path | None = Field(default=None, validation_alias=AliasChoices(
        "LIGHTLAB_UPLOAD_DIR", "upload_dir"), description="where uploaded meshes are stored (default: "
        "data_dir/meshes); a disk of their own keeps a full quota away from the database")

    # ------------------------------------------------------------ the render pool
    render_workers: int = Field(default=2, ge=1, le=64, description="worker processes that render")
    render_queue: int = Field(default=8, ge=0, description="jobs that may wait for a worker; more get 503")
    render_timeout_s: float = Field(default=30.0, gt=0, description="time limit of one job in a worker")
    render_queue_timeout_s: float | None = Field(default=None, gt=0, description="how long a job may wait for a "
                                                 "worker before it gets 503 (default: render_timeout_s)")
    render_prestart: bool = Field(default=True, description="start the workers with the app, not at the first job")
    worker_memory_bytes: int = Field(default=3 * GiB, ge=0, description="the memory one render worker may allocate "
                                     "(its data segment, RLIMIT_DATA); a job past it gets 422; 0: no limit")
    failure_cache_s: float = Field(default=60.0, ge=0, description="a render or comparison that failed (time "
                                   "limit, memory limit, a crashed worker) answers the same error at once for this "
                                   "long, instead of running again")

    # ------------------------------------------------------------ caches (each bounded in bytes)
    render_cache_bytes: int = Field(default=64 * MiB, ge=0, description="PNGs kept by the render cache")
    render_cache_entries: int = Field(default=512, ge=0, description="at most this many cached renders")
    mesh_cache_bytes: int = Field(default=64 * MiB, ge=0, description="the meshes' JSON (gzip) kept by the server "
                                  "for GET /api/meshes/{id}")
    worker_mesh_cache_bytes: int = Field(default=256 * MiB, ge=0, description="meshes each render worker keeps "
                                         "decoded between jobs")

    # ------------------------------------------------------------ per client (by peer address)
    # A class behind one NAT address is one client: the defaults leave room for a room of students.
    client_jobs_per_minute: float = Field(default=600.0, gt=0, description="render-pool jobs one client (peer "
                                          "address) may start per minute, sustained (cache hits are free); past it "
                                          "429 + Retry-After")
    client_burst: int = Field(default=120, ge=1, description="render-pool jobs one client may start at once before "
                              "its rate applies")
    client_concurrent_jobs: int = Field(default=8, ge=1, description="render-pool jobs of one client running or "
                                        "waiting at once; past it 429 + Retry-After")
    auth_failures_allowed: int = Field(default=5, ge=1, description="wrong instructor tokens one client may send "
                                       "per minute; past it 429 + Retry-After, the wait doubling")

    @field_validator("cors_origins", "trusted_proxies", mode="before")
    @classmethod
    def _split_list(cls, value: object) -> object:
        if isinstance(value, str):
            return [item.strip() for item in value.split(",") if item.strip()]
        return value

    @field_validator("trusted_proxies")
    @classmethod
    def _check_networks(cls, value: list[str]) -> list[str]:
        for item in value:
            try:
                ipaddress.ip_network(item, strict=False)
            except ValueError:
                raise ValueError(f"{item!r} is not an address or a network (for example 10.0.0.0/8)") from None
        return value

    @property
    def sqlalchemy_url(self) -> str:
        """The database URL, with psycopg 3 as the PostgreSQL driver."""
        if not self.database_url:
            return f"sqlite:///{(self.data_dir / 'lightlab.db').resolve()}"
        return normalize_url(self.database_url)

    @property
    def upload_dir(self) -> Path:
        return self.upload_dir_override or self.data_dir / "meshes"

    def limits(self) -> dict[str, int | float | None]:
        """Every limit by its name, as /api/health reports them."""
        names = [name for name, field in type(self).model_fields.items()
                 if field.annotation in (int, float, float | None) and name not in ("render_workers",)]
        return {name: getattr(self, name) for name in names}

"""The service's settings (pydantic-settings): command-line options, `LIGHTLAB_*` variables, `DATABASE_URL`.

Every limit the service enforces is here, with the default it has when nothing is said. Each
field reads the variable `LIGHTLAB_<NAME>` (for example `LIGHTLAB_MAX_VIEWPORT_PIXELS=262144`);
the database also reads plain `DATABASE_URL`, as hosting platforms and docker-compose set it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

from pydantic import AliasChoices, Field, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

from ..db.session import normalize_url
from ..presets import LESSONS_DIR

REPO_ROOT = Path(__file__).resolve().parents[3]
MiB = 1024 * 1024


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
    frontend_dir: Path = Field(default=REPO_ROOT / "frontend" / "dist", description="the built frontend, served at /")
    lessons_dir: Path = Field(default=LESSONS_DIR, description="the lesson presets, one JSON file each")

    # ------------------------------------------------------------ access
    instructor_token: str | None = Field(default=None, min_length=8,
                                         description="the bearer token instructors write presets with")
    cors_origins: Annotated[list[str], NoDecode] = Field(
        default_factory=list, description="origins allowed by CORS (comma-separated in the environment); none: off"
    )

    # ------------------------------------------------------------ limits
    max_body_bytes: int = Field(default=16 * MiB, ge=1024, description="any request body")
    max_upload_bytes: int = Field(default=16 * MiB, ge=1024, description="a mesh file uploaded to /api/meshes")
    max_upload_triangles: int = Field(default=500_000, ge=1, description="triangles in one uploaded mesh")
    max_viewport_pixels: int = Field(default=1024 * 1024, ge=1, description="viewport width x height of a render")
    max_scene_triangles: int = Field(default=1_000_000, ge=1, description="triangles of all objects of a scene")

    # ------------------------------------------------------------ the render pool
    render_workers: int = Field(default=2, ge=1, le=64, description="worker processes that render")
    render_queue: int = Field(default=8, ge=0, description="jobs that may wait for a worker; more get 503")
    render_timeout_s: float = Field(default=30.0, gt=0, description="time limit of one job in a worker")
    render_queue_timeout_s: float | None = Field(default=None, gt=0, description="how long a job may wait for a "
                                                 "worker before it gets 503 (default: render_timeout_s)")
    render_prestart: bool = Field(default=True, description="start the workers with the app, not at the first job")
    render_cache_bytes: int = Field(default=64 * MiB, ge=0, description="PNGs kept by the render cache")
    render_cache_entries: int = Field(default=512, ge=0, description="at most this many cached renders")

    @field_validator("cors_origins", mode="before")
    @classmethod
    def _split_origins(cls, value: object) -> object:
        if isinstance(value, str):
            return [origin.strip() for origin in value.split(",") if origin.strip()]
        return value

    @property
    def sqlalchemy_url(self) -> str:
        """The database URL, with psycopg 3 as the PostgreSQL driver."""
        if not self.database_url:
            return f"sqlite:///{(self.data_dir / 'lightlab.db').resolve()}"
        return normalize_url(self.database_url)

    @property
    def upload_dir(self) -> Path:
        return self.data_dir / "meshes"

"""Fixtures of the service's tests: settings on a temporary data folder, apps, clients, databases.

Persistence tests take the `database_url` fixture, which runs each test on SQLite and, when
`LIGHTLAB_TEST_POSTGRES_URL` names a PostgreSQL server (scripts/postgres.sh starts one in CI), on a
fresh database of that server too, dropped afterwards.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from lightlab.api import create_app
from lightlab.api.config import Settings
from lightlab.loopback import throwaway_database

TOKEN = "test-instructor-token-0123456789"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
POSTGRES_URL = os.environ.get("LIGHTLAB_TEST_POSTGRES_URL")

SettingsFactory = Callable[..., Settings]
# Every test client is one peer ("testclient"): the per-client limits are tested on their own
# (test_limits.py), and raised out of the way of the other tests.
UNLIMITED_CLIENTS: dict[str, Any] = {"client_jobs_per_minute": 1e6, "client_burst": 100_000,
                                     "client_concurrent_jobs": 1000, "auth_failures_allowed": 100_000}


def scene_bytes(scene: dict[str, Any]) -> bytes:
    return json.dumps(scene).encode()


def assert_error(response: Any, status: int, path: str | None = None, contains: str | None = None) -> dict[str, Any]:
    """The response is the service's JSON error with this status (and path, and words in its message)."""
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith("application/json")
    body = response.json()
    assert set(body) == {"error"}, body
    error = body["error"]
    assert error["status"] == status
    assert isinstance(error["message"], str) and error["message"]
    assert "Traceback" not in error["message"]
    if path is not None:
        assert error.get("path") == path, error
    if contains is not None:
        assert contains in error["message"], error
    return dict(error)


@pytest.fixture
def make_settings(tmp_path: Path) -> SettingsFactory:
    """Settings on `tmp_path/data` (override anything; `database_url=None` is SQLite there)."""

    def make(**overrides: Any) -> Settings:
        fields: dict[str, Any] = {"data_dir": tmp_path / "data", "instructor_token": TOKEN,
                                  "render_prestart": False, "render_workers": 1, "render_queue": 4,
                                  "frontend_dir": tmp_path / "no-frontend", **UNLIMITED_CLIENTS}
        fields.update(overrides)
        return Settings(**fields)

    return make


@pytest.fixture
def make_client(make_settings: SettingsFactory) -> Iterator[Callable[..., TestClient]]:
    """Clients of fresh apps (lifespan running), closed at the end of the test."""
    opened: list[TestClient] = []

    def make(settings: Settings | None = None, **overrides: Any) -> TestClient:
        app: FastAPI = create_app(settings or make_settings(**overrides))
        client = TestClient(app, raise_server_exceptions=False)
        client.__enter__()
        opened.append(client)
        return client

    yield make
    for client in reversed(opened):
        client.__exit__(None, None, None)


@pytest.fixture
def client(make_client: Callable[..., TestClient]) -> TestClient:
    return make_client()


def _postgres_database() -> Iterator[str]:
    """A fresh database on the test server, dropped afterwards."""
    assert POSTGRES_URL is not None
    with throwaway_database(POSTGRES_URL) as url:
        yield url


@pytest.fixture(params=["sqlite", "postgresql"])
def database_url(request: pytest.FixtureRequest) -> Iterator[str | None]:
    """None (SQLite in the data folder) or the URL of a fresh PostgreSQL database."""
    if request.param == "sqlite":
        yield None
        return
    if not POSTGRES_URL:
        pytest.skip("PostgreSQL: set LIGHTLAB_TEST_POSTGRES_URL (scripts/postgres.sh does, in CI)")
    yield from _postgres_database()


@pytest.fixture
def engine_url(tmp_path: Path, database_url: str | None) -> str:
    """An SQLAlchemy URL of a fresh, empty database of each backend (for migration tests)."""
    if database_url is None:
        return f"sqlite:///{tmp_path / 'lab.db'}"
    return database_url.replace("postgresql://", "postgresql+psycopg://", 1)

"""Which database errors are "the database cannot serve now" (503) and which are bugs (500), produced for real.

No server process: the errors come from real drivers (a SQLite file locked by another connection,
PostgreSQL's driver connecting to a port where nothing listens, a pool with no free connection), and
a small app with the service's handlers answers them.
"""

from __future__ import annotations

import contextlib
import logging
import socket
import sqlite3
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import Engine, exc, text
from sqlalchemy.pool import QueuePool

from lightlab.api.database import database_unavailable, install_database_handlers
from lightlab.api.errors import CatchAllMiddleware, install_handlers
from lightlab.db.session import engine_timeouts, make_engine
from lightlab.loopback import free_port

from .conftest import UNREACHABLE, error_of


@pytest.fixture
def sqlite_engine(tmp_path: Path) -> Iterator[Engine]:
    engine = make_engine(f"sqlite:///{tmp_path / 'lab.db'}", lock_timeout_s=0.2, pool_timeout_s=0.2)
    with engine.begin() as connection:
        connection.execute(text("CREATE TABLE t (x INTEGER PRIMARY KEY)"))
    yield engine
    engine.dispose()


@contextlib.contextmanager
def locked(path: Path) -> Iterator[None]:
    holder = sqlite3.connect(path, isolation_level=None)
    holder.execute("BEGIN EXCLUSIVE")
    try:
        yield
    finally:
        holder.execute("ROLLBACK")
        holder.close()


def raised(engine: Engine, statement: str) -> BaseException:
    with pytest.raises(exc.SQLAlchemyError) as info, engine.begin() as connection:
        connection.execute(text(statement))
    return info.value


def test_a_locked_sqlite_write_fails_within_the_lock_timeout(sqlite_engine: Engine, tmp_path: Path) -> None:
    with locked(tmp_path / "lab.db"):
        started = time.monotonic()
        error = raised(sqlite_engine, "INSERT INTO t VALUES (1)")
        waited = time.monotonic() - started
        with sqlite_engine.connect() as connection:  # WAL: reading goes on
            assert connection.execute(text("SELECT count(*) FROM t")).scalar() == 0
    assert 0.15 < waited < 3, waited
    found = database_unavailable(error, engine_timeouts(sqlite_engine))
    assert found is not None and found.reads_work and "locked" in found.cause, found
    assert found.message().startswith(UNREACHABLE)
    with sqlite_engine.begin() as connection:  # the lock is gone: the same engine writes
        connection.execute(text("INSERT INTO t VALUES (1)"))


def test_sqlite_errors_that_are_bugs_are_not_unavailability(sqlite_engine: Engine) -> None:
    assert database_unavailable(raised(sqlite_engine, "SELECT * FROM no_such_table")) is None
    with sqlite_engine.begin() as connection:
        connection.execute(text("INSERT INTO t VALUES (7)"))
    integrity = raised(sqlite_engine, "INSERT INTO t VALUES (7)")
    assert isinstance(integrity, exc.IntegrityError)
    assert database_unavailable(integrity) is None


def test_an_unopenable_sqlite_file_is_unavailability(tmp_path: Path) -> None:
    folder = tmp_path / "a-folder"
    folder.mkdir()
    engine = make_engine(f"sqlite:///{folder}")  # a folder where the file should be (a volume mounted wrong)
    found = database_unavailable(raised(engine, "SELECT 1"))
    assert found is not None and "cannot be opened" in found.cause, found


def test_a_postgres_server_that_is_not_there_is_unavailability() -> None:
    engine = make_engine(f"postgresql+psycopg://lab@127.0.0.1:{free_port()}/lab", connect_timeout_s=2)
    started = time.monotonic()
    error = raised(engine, "SELECT 1")
    assert time.monotonic() - started < 5
    found = database_unavailable(error)
    assert found is not None and found.cause == "cannot connect to the server" and not found.reads_work, found
    assert "127.0.0.1" not in found.message()  # where the database lives is for the log, not for clients


def test_a_postgres_server_that_does_not_answer_is_given_up_on_within_the_connect_timeout() -> None:
    with socket.socket() as silent:  # the handshake completes (the backlog), then no byte ever comes back
        silent.bind(("127.0.0.1", 0))
        silent.listen(8)
        engine = make_engine(f"postgresql+psycopg://lab@127.0.0.1:{silent.getsockname()[1]}/lab", connect_timeout_s=2)
        started = time.monotonic()
        error = raised(engine, "SELECT 1")
        waited = time.monotonic() - started
    assert waited < 6, waited
    found = database_unavailable(error, engine_timeouts(engine))
    assert found is not None and found.cause == "the server did not answer within 2 s", found


def test_a_pool_with_no_free_connection_is_unavailability(sqlite_engine: Engine) -> None:
    pool = sqlite_engine.pool
    assert isinstance(pool, QueuePool)
    held = [sqlite_engine.connect() for _ in range(pool.size() + pool._max_overflow)]
    try:
        with pytest.raises(exc.TimeoutError) as info:
            sqlite_engine.connect()
    finally:
        for connection in held:
            connection.close()
    found = database_unavailable(info.value, engine_timeouts(sqlite_engine))
    assert found is not None and "0.2 s" in found.cause, found


def test_the_app_answers_503_for_unavailability_and_500_for_a_bug(sqlite_engine: Engine, tmp_path: Path,
                                                                  caplog: pytest.LogCaptureFixture) -> None:
    app = FastAPI()
    install_handlers(app)
    install_database_handlers(app)
    app.add_middleware(CatchAllMiddleware)

    @app.post("/write")
    def write() -> dict[str, int]:
        with sqlite_engine.begin() as connection:
            connection.execute(text("INSERT INTO t VALUES (1)"))
        return {"written": 1}

    @app.get("/bug")
    def bug() -> dict[str, int]:
        with sqlite_engine.connect() as connection:
            connection.execute(text("SELECT * FROM no_such_table"))
        return {}

    client = TestClient(app, raise_server_exceptions=False)
    with caplog.at_level(logging.WARNING), locked(tmp_path / "lab.db"):
        answers = [client.post("/write") for _ in range(3)]
    for response in answers:
        error = error_of(response, 503)
        assert error["message"].startswith(UNREACHABLE), error
        assert response.headers["Retry-After"] == "5"
    outage = [r for r in caplog.records if r.name == "lightlab.db"]
    assert len(outage) == 1 and "database is locked" in outage[0].getMessage(), outage  # once, with the cause
    assert outage[0].exc_info is None  # and no traceback

    assert client.post("/write").json() == {"written": 1}  # back, without a restart
    assert client.get("/bug").status_code == 500  # a bug stays a bug: the catch-all's 500, with its traceback

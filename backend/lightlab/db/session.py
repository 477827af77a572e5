"""Engines and sessions: SQLite tuned for safe concurrent writes, PostgreSQL through psycopg 3; migrations.

SQLite runs in WAL mode with `synchronous=FULL` (a committed write survives a crash; a crash mid-write
leaves the last committed state) and a busy timeout, so concurrent writers wait for each other
instead of failing. Every write in `crud` starts with its UPDATE or INSERT, so a transaction takes
the write lock before it reads anything and never trips over a snapshot that went stale.

Every wait on the database is bounded, so that a database that is down, locked or out of connections
gives an error the service answers with 503 (`api/database.py`) instead of a request that hangs:
a write waits at most `lock_timeout_s` for a lock (SQLite's busy timeout, PostgreSQL's
`lock_timeout`), a request at most `pool_timeout_s` for a connection of the pool, and a new
PostgreSQL connection at most `connect_timeout_s` (TCP keepalives notice a server that went away
mid-query). The pool pings each connection before it is used (`pool_pre_ping`): connections broken
while the database was away are replaced, so the service recovers without a restart once it is back.

The lock timeout is a trade-off: long enough that writers queueing behind each other under load
(each holds the lock for one short transaction, milliseconds) never see it, short enough that a
write blocked by another process (a backup holding SQLite's write lock, a stuck PostgreSQL session)
is answered within seconds rather than after the client has given up.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from weakref import WeakKeyDictionary

from alembic import command
from alembic.config import Config
from sqlalchemy import Engine, create_engine, event, inspect
from sqlalchemy.engine import make_url
from sqlalchemy.orm import Session, sessionmaker

from ..resources import package_path

MIGRATIONS_DIR = package_path("db", "migrations")
LOCK_TIMEOUT_S = 5.0
CONNECT_TIMEOUT_S = 5
POOL_TIMEOUT_S = 10.0

log = logging.getLogger("lightlab.db")


def normalize_url(url: str) -> str:
    """`url` with psycopg 3 as the PostgreSQL driver (`postgres://` and `postgresql://` become
    `postgresql+psycopg://`); any other URL as it is."""
    for prefix in ("postgres://", "postgresql://"):
        if url.startswith(prefix):
            return "postgresql+psycopg://" + url[len(prefix):]
    return url


@dataclass(frozen=True)
class Timeouts:
    """How long a request may wait on the database, in seconds (see the module docstring)."""

    lock_s: float = LOCK_TIMEOUT_S
    connect_s: int = CONNECT_TIMEOUT_S
    pool_s: float = POOL_TIMEOUT_S


_timeouts: WeakKeyDictionary[Engine, Timeouts] = WeakKeyDictionary()


def engine_timeouts(engine: Engine) -> Timeouts:
    """The timeouts `engine` was made with (the defaults for an engine not made by `make_engine`)."""
    return _timeouts.get(engine, Timeouts())


def make_engine(url: str, *, lock_timeout_s: float = LOCK_TIMEOUT_S, connect_timeout_s: int = CONNECT_TIMEOUT_S,
                pool_timeout_s: float = POOL_TIMEOUT_S) -> Engine:
    """An engine for `url` with bounded waits; for SQLite the folder is created and the pragmas set on each
    connection, for PostgreSQL the lock timeout."""
    timeouts = Timeouts(lock_s=lock_timeout_s, connect_s=connect_timeout_s, pool_s=pool_timeout_s)
    parsed = make_url(url)
    if parsed.get_backend_name() == "sqlite":
        if parsed.database and parsed.database != ":memory:":
            Path(parsed.database).parent.mkdir(parents=True, exist_ok=True)
        engine = create_engine(url, pool_pre_ping=True, pool_timeout=pool_timeout_s,
                               connect_args={"timeout": lock_timeout_s, "check_same_thread": False})

        @event.listens_for(engine, "connect")
        def _sqlite_pragmas(dbapi_connection: Any, _record: Any) -> None:
            cursor = dbapi_connection.cursor()
            cursor.execute("PRAGMA journal_mode=WAL")
            cursor.execute("PRAGMA synchronous=FULL")
            cursor.execute("PRAGMA foreign_keys=ON")
            cursor.execute(f"PRAGMA busy_timeout={round(lock_timeout_s * 1000)}")
            cursor.close()

    else:
        connect_args: dict[str, Any] = {}
        if parsed.get_backend_name() == "postgresql":
            # libpq's own parameters (client side, so a pooler such as pgbouncer does not see them)
            connect_args = {"connect_timeout": connect_timeout_s, "keepalives": 1, "keepalives_idle": 30,
                            "keepalives_interval": 10, "keepalives_count": 3}
        engine = create_engine(url, pool_pre_ping=True, pool_size=10, max_overflow=20, pool_timeout=pool_timeout_s,
                               connect_args=connect_args)
        if parsed.get_backend_name() == "postgresql":

            @event.listens_for(engine, "connect")
            def _postgres_lock_timeout(dbapi_connection: Any, _record: Any) -> None:
                # A SET rather than the `options` startup parameter, which some poolers refuse.
                autocommit = dbapi_connection.autocommit
                dbapi_connection.autocommit = True
                cursor = dbapi_connection.cursor()
                cursor.execute(f"SET lock_timeout = {round(lock_timeout_s * 1000)}")
                cursor.close()
                dbapi_connection.autocommit = autocommit

    _timeouts[engine] = timeouts
    return engine


def session_factory(engine: Engine) -> sessionmaker[Session]:
    return sessionmaker(bind=engine, expire_on_commit=False)


def alembic_config() -> Config:
    """The Alembic configuration of the lab's migrations (no ini file needed)."""
    cfg = Config()
    cfg.set_main_option("script_location", str(MIGRATIONS_DIR))
    return cfg


def upgrade(engine: Engine) -> str | None:
    """Run the migrations up to the newest; answers the revision the database is at now."""
    with engine.begin() as connection:
        cfg = alembic_config()
        cfg.attributes["connection"] = connection  # env.py migrates on it
        command.upgrade(cfg, "head")
    return current_revision(engine)


def current_revision(engine: Engine) -> str | None:
    with engine.connect() as connection:
        if not inspect(connection).has_table("alembic_version"):
            return None
        row = connection.exec_driver_sql("SELECT version_num FROM alembic_version").first()
        return None if row is None else str(row[0])

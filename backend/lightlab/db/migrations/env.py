"""Alembic's environment: runs the migrations on the connection the service hands over, or on `DATABASE_URL`.

On PostgreSQL a transaction-scoped advisory lock serializes two processes that start at once, so
they never both try to create the tables.
"""

from __future__ import annotations

import logging.config
import os

from alembic import context
from sqlalchemy import Connection, create_engine

from lightlab.db.models import Base
from lightlab.db.session import normalize_url

config = context.config
target_metadata = Base.metadata
MIGRATION_LOCK = 0x11647  # pg_advisory_xact_lock key of the lab's migrations


def _url() -> str:
    url = config.get_main_option("sqlalchemy.url") or os.environ.get("DATABASE_URL")
    if not url:
        raise SystemExit("set DATABASE_URL (for example sqlite:///data/lightlab.db)")
    return normalize_url(url)


def _migrate(connection: Connection) -> None:
    if connection.dialect.name == "postgresql":
        connection.exec_driver_sql(f"SELECT pg_advisory_xact_lock({MIGRATION_LOCK})")
    context.configure(connection=connection, target_metadata=target_metadata,
                      render_as_batch=connection.dialect.name == "sqlite", compare_type=True)
    with context.begin_transaction():
        context.run_migrations()


def run_offline() -> None:
    context.configure(url=_url(), target_metadata=target_metadata, literal_binds=True)
    with context.begin_transaction():
        context.run_migrations()


def run_online() -> None:
    connection = config.attributes.get("connection")
    if connection is not None:
        _migrate(connection)
        return
    if config.config_file_name is not None:
        logging.config.fileConfig(config.config_file_name, disable_existing_loggers=False)
    engine = create_engine(_url())
    with engine.begin() as conn:
        _migrate(conn)
    engine.dispose()


if context.is_offline_mode():
    run_offline()
else:
    run_online()

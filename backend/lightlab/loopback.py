"""What starts servers on this machine needs: a free loopback port, and a throwaway PostgreSQL database.

Used by `lightlab crosscheck` (which starts a lab when none answers), the tests and the benchmark and
topology scripts, so that each of them starts its servers the same way.
"""

from __future__ import annotations

import socket
import uuid
from collections.abc import Iterator
from contextlib import contextmanager


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextmanager
def throwaway_database(server_url: str, prefix: str = "lightlab_t") -> Iterator[str]:
    """A fresh database on the PostgreSQL server of `server_url`, as a `postgresql://` URL; dropped on leaving,
    whatever connections are still open to it (and whether or not it still accepts new ones)."""
    import psycopg
    from sqlalchemy.engine import make_url

    name = f"{prefix}_{uuid.uuid4().hex[:12]}"
    admin = make_url(server_url).set(drivername="postgresql")
    dsn = admin.render_as_string(hide_password=False)
    with psycopg.connect(dsn, autocommit=True) as conn:
        conn.execute(f'CREATE DATABASE "{name}"')
    try:
        yield admin.set(database=name).render_as_string(hide_password=False)
    finally:
        with psycopg.connect(dsn, autocommit=True) as conn:
            conn.execute(f'ALTER DATABASE "{name}" ALLOW_CONNECTIONS true')
            conn.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')

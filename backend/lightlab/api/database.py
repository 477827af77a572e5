"""The database unreachable or failing: 503 with Retry-After, not a 500 with a traceback per request.

What needs the database (instructor presets and exercises, their writes, attempts) answers 503 while
it is down, locked or out of connections; lessons, the course, renders and comparisons never touch it
and keep working. `install_database_handlers(app)` turns the errors that mean "the database cannot
serve this now" into that answer:

- SQLAlchemy's pool timing out (`sqlalchemy.exc.TimeoutError`: no connection became free);
- a `DBAPIError` whose connection SQLAlchemy found broken (`connection_invalidated`), and every
  `InterfaceError` (the driver's connection is closed or unusable);
- an `OperationalError` of the driver that means the server or file cannot serve: psycopg's failure to
  connect (no SQLSTATE; no answer within the connect timeout), a lost connection (class 08), the
  server shutting down or refusing connections (57, 55000), out of resources (53: too many
  connections, disk full), an I/O error (58), a lock not granted within the lock timeout (55P03) or a
  statement cancelled (57014); SQLite's busy and locked database, a file it cannot open, read or
  write (`SQLITE_BUSY`, `SQLITE_LOCKED`, `SQLITE_CANTOPEN`, `SQLITE_IOERR`, `SQLITE_FULL`,
  `SQLITE_READONLY`, `SQLITE_PROTOCOL`).

Any other database error (no such table, a constraint a route did not expect) is a bug and goes on to
the catch-all 500, which logs its traceback. The outage is logged once with its cause, as a warning
without a traceback, and again only when the cause changes or after a quiet minute; the requests
answered 503 in between are counted in the next line. The service needs no restart when the database
is back: the pool pings each connection before use (`db/session.py`).
"""

from __future__ import annotations

import logging
import sqlite3
import threading
import time
from dataclasses import dataclass

from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse
from sqlalchemy import Engine
from sqlalchemy import exc as sa_exc

from ..db.session import Timeouts, engine_timeouts
from .errors import error_response

log = logging.getLogger("lightlab.db")

RETRY_AFTER_S = 5
QUIET_S = 60.0  # an outage with no failed request for this long is over: the next one is logged anew

_SQLITE_UNAVAILABLE = {
    "SQLITE_BUSY": "its file is locked by another process (a write waited {lock} s for the lock)",
    "SQLITE_LOCKED": "a table is locked by another connection",
    "SQLITE_CANTOPEN": "its file cannot be opened",
    "SQLITE_IOERR": "reading or writing its file failed (a disk I/O error)",
    "SQLITE_FULL": "the disk it is on is full",
    "SQLITE_READONLY": "its file cannot be written (read-only)",
    "SQLITE_PROTOCOL": "its file's locking failed",
}
_POSTGRES_UNAVAILABLE = {  # SQLSTATE, or its class of two characters
    "08": "the connection to the server failed",
    "53": "the server is out of resources (too many connections, memory or disk)",
    "55000": "the server does not accept connections to it now",
    "55P03": "a lock was not granted within {lock} s",
    "57014": "a statement was cancelled (a timeout, or the server's administrator)",
    "57": "the server is shutting down or refusing connections",
    "58": "the server had an I/O error",
}


@dataclass(frozen=True)
class Unavailable:
    """Why the database cannot serve now: `cause` in a few words for the client (no host, port or file
    name); `reads_work` when only writes are refused (SQLite's write lock is held: readers go on)."""

    cause: str
    reads_work: bool = False

    def message(self) -> str:
        what = ("Writes to instructor presets, exercises and attempts fail until it is free (reading them "
                "still works)" if self.reads_work else
                "Instructor presets, exercises and attempts cannot be read or written until it is back")
        return (f"the database is unreachable: {self.cause}. {what}; lessons, the course, renders and comparisons "
                f"still work. Try again in {RETRY_AFTER_S} s")


def database_unavailable(exc: BaseException, timeouts: Timeouts | None = None) -> Unavailable | None:
    """Why `exc` means the database cannot serve now, or None when it is some other error (a bug, to be
    answered 500)."""
    t = timeouts or Timeouts()
    if isinstance(exc, sa_exc.TimeoutError):
        return Unavailable(f"no connection to it became free within {t.pool_s:g} s")
    orig: BaseException = exc
    if isinstance(exc, sa_exc.DBAPIError):
        if exc.connection_invalidated:
            return Unavailable("the connection to it was lost")
        if isinstance(exc, sa_exc.InterfaceError):
            return Unavailable("the connection to it is unusable")
        orig = exc.orig or exc
    if isinstance(orig, sqlite3.DatabaseError):
        name = str(getattr(orig, "sqlite_errorname", ""))
        for prefix, why in _SQLITE_UNAVAILABLE.items():
            if name == prefix or name.startswith(prefix + "_"):
                return Unavailable(why.format(lock=f"{t.lock_s:g}"), reads_work=prefix == "SQLITE_BUSY")
        return None
    if isinstance(orig, sqlite3.InterfaceError):
        return Unavailable("the connection to it is unusable")
    return _postgres_unavailable(orig, t)


def _postgres_unavailable(orig: BaseException, t: Timeouts) -> Unavailable | None:
    try:
        import psycopg
    except ImportError:  # no PostgreSQL driver: no PostgreSQL errors either
        return None
    if isinstance(orig, psycopg.InterfaceError):
        return Unavailable("the connection to it is unusable")
    if not isinstance(orig, psycopg.OperationalError):
        return None
    timeout = getattr(psycopg.errors, "ConnectionTimeout", None)  # psycopg >= 3.1.8
    if timeout is not None and isinstance(orig, timeout):
        return Unavailable(f"the server did not answer within {t.connect_s} s")
    sqlstate = orig.sqlstate
    if sqlstate is None:  # raised by libpq itself: refused, host not found, connection lost
        return Unavailable("cannot connect to the server" if "connection failed" in str(orig)
                           else "the connection to it failed")
    why = _POSTGRES_UNAVAILABLE.get(sqlstate) or _POSTGRES_UNAVAILABLE.get(sqlstate[:2])
    return None if why is None else Unavailable(why.format(lock=f"{t.lock_s:g}"))


class _OutageLog:
    """Logs an outage once with its cause (no traceback), then only when the cause changes or after `QUIET_S`."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._cause: str | None = None
        self._last = 0.0
        self._answered = 0  # 503s since the last line

    def failed(self, request: Request, cause: str, exc: BaseException) -> None:
        now = time.monotonic()
        with self._lock:
            new = cause != self._cause or now - self._last > QUIET_S
            answered, self._answered = self._answered, (0 if new else self._answered + 1)
            self._cause, self._last = cause, now
        if new:
            since = f" ({answered} more requests answered 503 since the last report)" if answered else ""
            log.warning("the database is unreachable: %s; requests that need it answer 503 until it is back%s "
                        "(first: %s %s; %s)", cause, since, request.method, request.url.path, _driver_error(exc))


def _driver_error(exc: BaseException) -> str:
    """The driver's error in one line, for the log (where host, port and file names may be shown)."""
    orig = (exc.orig or exc) if isinstance(exc, sa_exc.DBAPIError) else exc
    first = " ".join(str(orig).split())
    return f"{type(orig).__module__}.{type(orig).__name__}: {first[:500]}"


def _engine_of(request: Request) -> Engine | None:
    engine = getattr(getattr(request.app.state, "lightlab", None), "engine", None)
    return engine if isinstance(engine, Engine) else None


def install_database_handlers(app: FastAPI) -> None:
    """503 + Retry-After for the errors of an unreachable or failing database (see the module docstring)."""
    outages = _OutageLog()

    async def handler(request: Request, exc: Exception) -> JSONResponse:
        engine = _engine_of(request)
        unavailable = database_unavailable(exc, engine_timeouts(engine) if engine is not None else None)
        if unavailable is None:
            raise exc  # not the database being away: a bug, for the catch-all's 500 and traceback
        outages.failed(request, unavailable.cause, exc)
        return error_response(503, unavailable.message(), headers={"Retry-After": str(RETRY_AFTER_S)})

    kinds: list[type[Exception]] = [sa_exc.DBAPIError, sa_exc.TimeoutError, sqlite3.OperationalError]
    try:
        import psycopg
    except ImportError:
        pass
    else:
        kinds += [psycopg.OperationalError, psycopg.InterfaceError]
    for kind in kinds:
        app.add_exception_handler(kind, handler)


__all__ = ["RETRY_AFTER_S", "Unavailable", "database_unavailable", "install_database_handlers"]

"""Fixtures of the fault tests: a real `lightlab serve` on loopback, killed, starved or left without Mesa.

Each server is its own process group (`start_new_session`), so that a test can kill the service the way
an out-of-memory killer or `docker kill` does: SIGKILL to the server and its render workers at once.
Its output goes to a file (`log`), which a test reads for what the service logged.

`database` runs a test on SQLite (in the server's data folder) and, when `LIGHTLAB_TEST_POSTGRES_URL`
names a PostgreSQL server (`LIGHTLAB_POSTGRES=1 source scripts/postgres.sh` starts one), on a fresh
database of that server, dropped afterwards. Only that database is ever made unreachable: the shared
server keeps running for the tests beside it.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import pytest
from sqlalchemy.engine import make_url

from lightlab.loopback import free_port, throwaway_database
from support import small_scene

TOKEN = "faults-instructor-token-0123456789"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
POSTGRES_URL = os.environ.get("LIGHTLAB_TEST_POSTGRES_URL")
START_TIMEOUT_S = 90.0  # a loaded two-core machine, workers importing numpy, trimesh and PyOpenGL
UNREACHABLE = "the database is unreachable"


def preset_body(slug: str, title: str, **fields: Any) -> dict[str, Any]:
    body: dict[str, Any] = {"slug": slug, "title": title, "description": "written by a fault test",
                            "author": "faults", "tags": ["faults"], "scene": small_scene()}
    body.update(fields)
    return body


def error_of(response: httpx.Response, status: int | None = None) -> dict[str, Any]:
    """The service's JSON error (and its status, when given); never a 500, never a traceback."""
    assert response.status_code != 500, response.text
    if status is not None:
        assert response.status_code == status, response.text
    assert 400 <= response.status_code < 600, response.text
    assert response.headers["content-type"].startswith("application/json"), response.text
    body = response.json()
    assert set(body) == {"error"}, body
    error = body["error"]
    assert error["status"] == response.status_code
    assert isinstance(error["message"], str) and error["message"]
    assert "Traceback" not in error["message"]
    return dict(error)


# --------------------------------------------------------------------------- the server


@dataclass
class LabServer:
    """`lightlab serve` in a process group of its own; `start` waits until it answers."""

    data_dir: Path
    database_url: str | None = None
    workers: int = 1
    prestart: bool = False
    env: dict[str, str] = field(default_factory=dict)
    port: int = 0
    process: subprocess.Popen[bytes] | None = None
    log_path: Path | None = None
    starts: int = 0

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    @property
    def pid(self) -> int:
        assert self.process is not None
        return self.process.pid

    def start(self) -> LabServer:
        self.port = free_port()
        self.starts += 1
        self.log_path = self.data_dir.parent / f"{self.data_dir.name}-serve-{self.starts}.log"
        env = {k: v for k, v in os.environ.items() if not k.startswith("LIGHTLAB_") and k != "DATABASE_URL"}
        env.update({"LIGHTLAB_INSTRUCTOR_TOKEN": TOKEN, "LIGHTLAB_RENDER_PRESTART": str(self.prestart).lower()})
        if self.database_url:
            env["LIGHTLAB_DATABASE_URL"] = self.database_url
        env.update(self.env)
        with self.log_path.open("wb") as log:
            self.process = subprocess.Popen(
                [sys.executable, "-m", "lightlab.cli", "serve", "--port", str(self.port),
                 "--data-dir", str(self.data_dir), "--render-workers", str(self.workers), "--log-level", "warning"],
                stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        deadline = time.monotonic() + START_TIMEOUT_S
        while True:
            if self.process.poll() is not None:
                pytest.fail(f"lightlab serve exited with {self.process.returncode}:\n{self.log()}")
            try:
                if httpx.get(f"{self.url}/api/health", timeout=5).status_code == 200:
                    break
            except httpx.TransportError:
                pass
            if time.monotonic() > deadline:
                pytest.fail(f"lightlab serve did not answer within {START_TIMEOUT_S:g} s:\n{self.log()}")
            time.sleep(0.05)
        if self.prestart:
            self.wait_for_workers(self.workers)
        return self

    def health(self) -> dict[str, Any]:
        response = httpx.get(f"{self.url}/api/health", timeout=10)
        assert response.status_code == 200, response.text
        return dict(response.json())

    def wait_for_workers(self, count: int, timeout_s: float = START_TIMEOUT_S) -> None:
        deadline = time.monotonic() + timeout_s
        while self.health()["render_pool"]["running_workers"] < count:
            if time.monotonic() > deadline:
                pytest.fail(f"the render workers did not start within {timeout_s:g} s:\n{self.log()}")
            time.sleep(0.1)

    def log(self) -> str:
        return "" if self.log_path is None else self.log_path.read_text(errors="replace")

    def workers_pids(self) -> list[int]:
        """The render workers: the server's children started by multiprocessing's `spawn` (not its resource
        tracker)."""
        return [pid for pid in children(self.pid) if "spawn_main" in cmdline(pid)]

    def kill(self) -> None:
        """SIGKILL to the server and its workers at once, as an out-of-memory killer or `docker kill` would."""
        assert self.process is not None
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.process.pid, signal.SIGKILL)
        self.process.wait(timeout=30)

    def stop(self) -> None:
        """Ctrl-C (a clean stop), then SIGKILL to whatever is left of the group."""
        if self.process is None:
            return
        if self.process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                self.process.send_signal(signal.SIGINT)
            with contextlib.suppress(subprocess.TimeoutExpired):
                self.process.wait(timeout=20)
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.process.pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.process.wait(timeout=10)


def children(pid: int) -> list[int]:
    """The live child processes of `pid`, read from /proc (the parent is the 4th field of /proc/N/stat)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()  # after the command name, which may hold spaces
        if int(fields[1]) == pid and fields[0] != "Z":
            found.append(int(entry.name))
    return sorted(found)


def cmdline(pid: int) -> str:
    try:
        return (Path("/proc") / str(pid) / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def cpu_seconds(pid: int) -> float:
    """User and system CPU time of `pid` so far."""
    stat = (Path("/proc") / str(pid) / "stat").read_text()
    fields = stat[stat.rindex(")") + 2:].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def alive(pid: int) -> bool:
    try:
        state = (Path("/proc") / str(pid) / "stat").read_text()
    except OSError:
        return False
    return state[state.rindex(")") + 2] != "Z"


# --------------------------------------------------------------------------- the databases


@dataclass
class Database:
    """The database a test's server uses, and the means to take it away and bring it back."""

    backend: str  # sqlite | postgresql
    data_dir: Path
    url: str | None = None  # None: SQLite in data_dir (what `lightlab serve` does without a URL)

    @property
    def sqlalchemy_url(self) -> str:
        if self.url is None:
            return f"sqlite:///{self.data_dir / 'lightlab.db'}"
        return self.url.replace("postgresql://", "postgresql+psycopg://", 1)

    def server(self, **options: Any) -> LabServer:
        return LabServer(data_dir=self.data_dir, database_url=self.url, **options)

    @contextlib.contextmanager
    def unreachable(self) -> Iterator[None]:
        """While the block runs: SQLite locked by another process holding an exclusive write transaction;
        PostgreSQL refusing connections to this database, the server's connections to it cut."""
        if self.backend == "sqlite":
            with sqlite_write_lock(self.data_dir / "lightlab.db"):
                yield
            return
        assert self.url is not None and POSTGRES_URL is not None
        name = make_url(self.url).database
        with _admin() as admin:
            admin.execute(f'ALTER DATABASE "{name}" ALLOW_CONNECTIONS false')
            admin.execute("SELECT pg_terminate_backend(pid) FROM pg_stat_activity "
                          "WHERE datname = %s AND pid <> pg_backend_pid()", (name,))
        try:
            yield
        finally:
            with _admin() as admin:
                admin.execute(f'ALTER DATABASE "{name}" ALLOW_CONNECTIONS true')


@contextlib.contextmanager
def sqlite_write_lock(path: Path) -> Iterator[None]:
    """Another process holding `BEGIN EXCLUSIVE` on the SQLite file while the block runs (in WAL mode that
    takes the write lock: readers go on, writers wait)."""
    assert path.is_file(), path
    holder = subprocess.Popen(
        [sys.executable, "-c",
         "import sqlite3, sys\n"
         "db = sqlite3.connect(sys.argv[1], isolation_level=None)\n"
         "db.execute('BEGIN EXCLUSIVE')\n"
         "db.execute('UPDATE alembic_version SET version_num = version_num')\n"
         "print('locked', flush=True)\n"
         "sys.stdin.read()\n"
         "db.execute('ROLLBACK')\n", str(path)],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "locked"
        yield
    finally:
        assert holder.stdin is not None
        holder.stdin.close()
        holder.wait(timeout=30)


@contextlib.contextmanager
def _admin() -> Iterator[Any]:
    import psycopg

    assert POSTGRES_URL is not None
    dsn = make_url(POSTGRES_URL).set(drivername="postgresql").render_as_string(hide_password=False)
    with psycopg.connect(dsn, autocommit=True) as conn:
        yield conn


def _postgres_database() -> Iterator[str]:
    """A fresh database on the test server, dropped afterwards (also after a test made it refuse connections)."""
    assert POSTGRES_URL is not None
    with throwaway_database(POSTGRES_URL, "lightlab_f") as url:
        yield url


@pytest.fixture(params=["sqlite", "postgresql"])
def database(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[Database]:
    """SQLite in the test's data folder, or a fresh PostgreSQL database (skipped without a server)."""
    if request.param == "sqlite":
        yield Database("sqlite", tmp_path / "data")
        return
    if not POSTGRES_URL:
        pytest.skip("PostgreSQL: set LIGHTLAB_TEST_POSTGRES_URL (LIGHTLAB_POSTGRES=1 source scripts/postgres.sh)")
    for url in _postgres_database():
        yield Database("postgresql", tmp_path / "data", url)


@pytest.fixture(scope="session")
def render_lab(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LabServer]:
    """One server on SQLite with one render worker started, shared by the tests that render and never lock
    or kill more than a worker of it."""
    server = LabServer(data_dir=tmp_path_factory.mktemp("render-lab") / "data", prestart=True)
    try:
        yield server.start()
    finally:
        server.stop()


@pytest.fixture
def rendered_png(render_lab: LabServer) -> bytes:
    """The reference render of `small_scene()`, for comparisons."""
    response = httpx.post(f"{render_lab.url}/api/render", json=small_scene(), timeout=60)
    assert response.status_code == 200, response.text
    return response.content


def integrity_check(path: Path) -> str:
    """SQLite's own check of the file (`ok` when the pages and indexes are sound)."""
    with contextlib.closing(sqlite3.connect(path)) as db:
        return str(db.execute("PRAGMA integrity_check").fetchone()[0])


def compare(base: str, png: bytes, scene: dict[str, Any] | None = None, **fields: str) -> httpx.Response:
    data = {"scene": json.dumps(scene or small_scene()), **fields}
    return httpx.post(f"{base}/api/compare", data=data, files={"image": ("image.png", png, "image/png")}, timeout=60)

"""The lab as a service of several replicas, on this machine: N `lightlab serve` behind HAProxy, on loopback.

Each replica has a data folder of its own, as on a machine of its own, and all of them share one
PostgreSQL database: a fresh one made on the server of LIGHTLAB_TEST_POSTGRES_URL (`LIGHTLAB_POSTGRES=1
source scripts/postgres.sh` starts one) and dropped afterwards, or the one `database_url` names (kept).
The load balancer runs deploy/haproxy.cfg, the file docker-compose.yml runs, with loopback servers in
place of Docker's DNS. Every process listens on 127.0.0.1 on a free port; nothing leaves loopback.

    from topology import Topology            # scripts/ on sys.path
    with Topology(replicas=2) as lab:
        httpx.get(f"{lab.url}/api/presets")  # through the load balancer
        lab.kill(0)                          # SIGKILL to replica 0 and its render workers
        lab.restart(0)                       # the same port and data folder, waits until it answers

    .venv/bin/python scripts/topology.py --replicas 2   # prints the URLs, runs until Ctrl-C

Everything (replicas, HAProxy, the database made for it, the temporary folder) is stopped and removed
when the block ends, even when it ends with an error.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import types
import urllib.error
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from lightlab.loopback import free_port, throwaway_database

REPO_ROOT = Path(__file__).resolve().parents[1]
HAPROXY_TEMPLATE = REPO_ROOT / "deploy" / "haproxy.cfg"
BACKEND = "lab"  # the backend section of deploy/haproxy.cfg, whose servers the replicas are
START_TIMEOUT_S = 90.0  # a loaded two-core machine: each replica imports numpy, trimesh, SQLAlchemy and runs migrations


class TopologyError(RuntimeError):
    """The topology could not be started; the message says which part and shows its log."""


def _answers(url: str, timeout_s: float = 5.0) -> bool:
    try:
        with urllib.request.urlopen(f"{url}/api/health", timeout=timeout_s) as response:
            return bool(response.status == 200)
    except (OSError, urllib.error.URLError):
        return False


def _tail(path: Path, lines: int = 40) -> str:
    try:
        text = path.read_text(errors="replace")
    except OSError:
        return f"({path} was not written)"
    return "\n".join(text.splitlines()[-lines:])


def _stop_group(process: subprocess.Popen[bytes] | None, grace_s: float = 20.0) -> None:
    """SIGTERM (a clean stop for uvicorn; never ignored, unlike a SIGINT inherited as ignored from a background
    shell), then SIGKILL to whatever is left of the process group."""
    if process is None:
        return
    if process.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            process.send_signal(signal.SIGTERM)
        with contextlib.suppress(subprocess.TimeoutExpired):
            process.wait(timeout=grace_s)
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(process.pid, signal.SIGKILL)  # its render workers too
    with contextlib.suppress(subprocess.TimeoutExpired):
        process.wait(timeout=10)


# --------------------------------------------------------------------------- the load balancer's configuration


def _wait_for(ready: Callable[[], bool], process: subprocess.Popen[bytes], log_path: Path, timeout_s: float,
              what: str, step_s: float) -> None:
    """Until `ready()`; a TopologyError showing the log's end when `process` exits first or time runs out."""
    deadline = time.monotonic() + timeout_s
    while not ready():
        if process.poll() is not None:
            raise TopologyError(f"{what} exited with {process.returncode}; its log {log_path}:\n{_tail(log_path)}")
        if time.monotonic() > deadline:
            raise TopologyError(f"{what} did not answer /api/health within {timeout_s:g} s; its log "
                                f"{log_path}:\n{_tail(log_path)}")
        time.sleep(step_s)


def _replace_once(text: str, pattern: str, replacement: str, what: str) -> str:
    new, count = re.subn(pattern, replacement, text, flags=re.MULTILINE)
    if count != 1:
        raise TopologyError(f"{HAPROXY_TEMPLATE}: expected exactly one {what} (pattern {pattern!r}), found {count}; "
                            "scripts/topology.py fills in that line for loopback")
    return new


def loopback_config(template: str, lb_port: int, replica_ports: list[int], admin_socket: Path) -> str:
    """deploy/haproxy.cfg for loopback: the bind port, one `server` per replica in place of the
    `server-template` that Docker's DNS fills, no `resolvers` section, and an admin socket for the
    servers' states. The defaults and the backend's checks, retries and headers stay as they are."""
    text = _replace_once(text=template, pattern=r"^(\s*)bind\s+:\d+\s*$", replacement=rf"\g<1>bind 127.0.0.1:{lb_port}",
                         what="`bind :PORT` line")
    servers = "\n".join(f"    server {BACKEND}{i + 1} 127.0.0.1:{port}" for i, port in enumerate(replica_ports))
    text = _replace_once(text, r"^\s*server-template\s.*$", servers, "`server-template` line")
    text = _replace_once(text, r"^resolvers\s+docker\s*\n(?:[ \t]+\S.*\n)*\n?", "", "`resolvers docker` section")
    return _replace_once(text, r"^(global\s*)$", rf"\g<1>\n    stats socket {admin_socket} mode 600 level user",
                         "`global` section")


# --------------------------------------------------------------------------- the replicas


@dataclass
class Replica:
    """One `lightlab serve`, a process group of its own (a kill takes its render workers too)."""

    name: str  # its server's name in the load balancer's configuration and log
    port: int
    data_dir: Path
    log_path: Path
    process: subprocess.Popen[bytes] | None = None

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def log(self) -> str:
        return self.log_path.read_text(errors="replace") if self.log_path.exists() else ""

    def running(self) -> bool:
        return self.process is not None and self.process.poll() is None


class Topology:
    """N replicas on one PostgreSQL database behind HAProxy, on loopback; a context manager (see the module)."""

    def __init__(self, replicas: int = 2, *, admin_url: str | None = None, database_url: str | None = None,
                 token: str | None = None, render_workers: int | None = None, env: dict[str, str] | None = None,
                 lb_port: int | None = None, log_level: str = "info", workdir: Path | None = None) -> None:
        if replicas < 1:
            raise ValueError(f"replicas: at least 1 (got {replicas})")
        self.count = replicas
        self.admin_url = admin_url or os.environ.get("LIGHTLAB_TEST_POSTGRES_URL")
        self._given_database_url = database_url
        if database_url is None and not self.admin_url:
            raise TopologyError("no PostgreSQL server: set LIGHTLAB_TEST_POSTGRES_URL (`LIGHTLAB_POSTGRES=1 source "
                                "scripts/postgres.sh` starts one on loopback) or give database_url")
        self.token = token or os.environ.get("LIGHTLAB_INSTRUCTOR_TOKEN") or secrets.token_urlsafe(32)
        self.render_workers = render_workers
        self.extra_env = dict(env or {})
        self.lb_port = lb_port or 0
        self.log_level = log_level
        self._workdir_given = workdir
        self.workdir = Path()
        self.database_url = ""
        self._database = contextlib.ExitStack()  # the throwaway database, when this topology made one
        self.replicas: list[Replica] = []
        self.lb_process: subprocess.Popen[bytes] | None = None
        self.lb_config = Path()
        self.lb_log_path = Path()
        self.lb_pid_path = Path()
        self.admin_socket = Path()
        self.token_file = Path()

    # ------------------------------------------------------------ start and stop

    def __enter__(self) -> Topology:
        try:
            self._start()
        except BaseException:
            self.stop()
            raise
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: types.TracebackType | None) -> None:
        self.stop()

    def _start(self) -> None:
        if shutil.which("haproxy") is None:
            raise TopologyError("haproxy is not installed: scripts/setup.sh installs Debian's haproxy "
                                "(apt-get install haproxy)")
        if self._workdir_given is not None:
            self.workdir = self._workdir_given
            self.workdir.mkdir(parents=True, exist_ok=True)
        else:
            self.workdir = Path(tempfile.mkdtemp(prefix="lightlab-topology-"))
        self.token_file = self.workdir / "instructor-token"
        self.token_file.touch(mode=0o600)
        self.token_file.write_text(self.token + "\n")
        self.database_url = self._given_database_url or self._make_database()
        self.replicas = [Replica(name=f"{BACKEND}{i + 1}", port=free_port(), data_dir=self.workdir / f"replica{i + 1}",
                                 log_path=self.workdir / f"replica{i + 1}.log") for i in range(self.count)]
        for replica in self.replicas:  # all at once: they start in parallel, then each is waited for
            self._spawn(replica)
        for replica in self.replicas:
            self._wait_until_answers(replica)
        self._start_balancer()

    def _make_database(self) -> str:
        assert self.admin_url is not None
        return self._database.enter_context(throwaway_database(self.admin_url, "lightlab_topo"))

    def _drop_database(self) -> None:
        self._database.close()

    def replica_env(self) -> dict[str, str]:
        """What every replica is given: this environment less its own lab settings, then the shared ones."""
        env = {k: v for k, v in os.environ.items() if not k.startswith("LIGHTLAB_") and k != "DATABASE_URL"}
        env.update({"DATABASE_URL": self.database_url, "LIGHTLAB_INSTRUCTOR_TOKEN": self.token,
                    "LIGHTLAB_TRUSTED_PROXIES": "127.0.0.1", "PYTHONUNBUFFERED": "1"})
        env.update(self.extra_env)
        return env

    def _spawn(self, replica: Replica) -> None:
        replica.data_dir.mkdir(parents=True, exist_ok=True)
        command = [sys.executable, "-m", "lightlab.cli", "serve", "--host", "127.0.0.1", "--port", str(replica.port),
                   "--data-dir", str(replica.data_dir), "--log-level", self.log_level]
        if self.render_workers is not None:
            command += ["--render-workers", str(self.render_workers)]
        with replica.log_path.open("ab") as log:
            replica.process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                               env=self.replica_env(), cwd=self.workdir, start_new_session=True)

    def _wait_until_answers(self, replica: Replica, timeout_s: float = START_TIMEOUT_S) -> None:
        assert replica.process is not None
        _wait_for(lambda: _answers(replica.url), replica.process, replica.log_path, timeout_s,
                  f"replica {replica.name} ({replica.url})", 0.1)

    def _start_balancer(self) -> None:
        self.lb_port = self.lb_port or free_port()
        self.lb_config = self.workdir / "haproxy.cfg"
        self.lb_log_path = self.workdir / "haproxy.log"
        self.lb_pid_path = self.workdir / "haproxy.pid"
        self.admin_socket = self.workdir / "haproxy.sock"
        self.lb_config.write_text(loopback_config(HAPROXY_TEMPLATE.read_text(), self.lb_port,
                                                  [r.port for r in self.replicas], self.admin_socket))
        with self.lb_log_path.open("ab") as log:
            # -db: in the foreground, a child of this process, stopped with the topology
            self.lb_process = subprocess.Popen(["haproxy", "-db", "-f", str(self.lb_config)], stdin=subprocess.DEVNULL,
                                               stdout=log, stderr=subprocess.STDOUT, cwd=self.workdir,
                                               start_new_session=True)
        self.lb_pid_path.write_text(f"{self.lb_process.pid}\n")  # haproxy -p writes none in the foreground
        _wait_for(lambda: self.admin_socket.exists() and _answers(self.url), self.lb_process, self.lb_log_path, 30,
                  f"haproxy ({self.url}, on {self.lb_config})", 0.05)
        self.wait_until_in_service()

    def stop(self) -> None:
        """Stops the load balancer and every replica, drops the database made for them, removes the folder."""
        errors: list[str] = []
        with contextlib.suppress(Exception):
            _stop_group(self.lb_process, grace_s=5)
        for replica in self.replicas:
            try:
                _stop_group(replica.process)
            except Exception as exc:
                errors.append(f"replica {replica.name}: {exc}")
        try:
            self._drop_database()
        except Exception as exc:
            errors.append(f"dropping database {self.database_url}: {exc}")
        if self._workdir_given is None and self.workdir != Path() and self.workdir.exists():
            shutil.rmtree(self.workdir, ignore_errors=True)
        if errors:
            raise TopologyError("; ".join(errors))

    # ------------------------------------------------------------ what tests and people use

    @property
    def url(self) -> str:
        """The load balancer's URL: what clients use."""
        return f"http://127.0.0.1:{self.lb_port}"

    def kill(self, index: int) -> None:
        """SIGKILL to the replica and its render workers at once, as an out-of-memory killer or `docker kill`."""
        replica = self.replicas[index]
        assert replica.process is not None
        with contextlib.suppress(ProcessLookupError):
            os.killpg(replica.process.pid, signal.SIGKILL)
        replica.process.wait(timeout=30)

    def restart(self, index: int, timeout_s: float = START_TIMEOUT_S) -> None:
        """Starts the replica again (stopping it first if it runs) on its port and data folder, and waits until
        it answers; the load balancer takes it back after its health checks pass (`wait_until_in_service`)."""
        replica = self.replicas[index]
        if replica.running():
            _stop_group(replica.process)
        self._spawn(replica)
        self._wait_until_answers(replica, timeout_s)

    def servers(self) -> dict[str, str]:
        """The load balancer's view: each replica's server name -> its state (UP, DOWN, ...), from the admin socket."""
        with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
            s.settimeout(5)
            s.connect(str(self.admin_socket))
            s.sendall(b"show stat\n")
            chunks = []
            while chunk := s.recv(65536):
                chunks.append(chunk)
        lines = b"".join(chunks).decode().splitlines()
        header = lines[0].lstrip("# ").split(",")
        px, sv, status = header.index("pxname"), header.index("svname"), header.index("status")
        states = {}
        for line in lines[1:]:
            fields = line.split(",")
            if len(fields) > status and fields[px] == BACKEND and fields[sv] not in ("BACKEND", "FRONTEND"):
                states[fields[sv]] = fields[status]
        return states

    def wait_until_in_service(self, names: list[str] | None = None, timeout_s: float = 30.0) -> None:
        """Waits until the load balancer sends requests to these replicas (default: all)."""
        wanted = names or [r.name for r in self.replicas]
        deadline = time.monotonic() + timeout_s
        while True:
            states = self.servers()
            if all(states.get(name) == "UP" for name in wanted):  # "UP 1/2" is between states
                return
            if time.monotonic() > deadline:
                raise TopologyError(f"the load balancer does not send requests to {', '.join(wanted)} after "
                                    f"{timeout_s:g} s: its servers are {states}")
            time.sleep(0.1)

    def lb_log(self) -> str:
        return self.lb_log_path.read_text(errors="replace") if self.lb_log_path.exists() else ""

    def served_by(self, marker: str, timeout_s: float = 5.0) -> list[str]:
        """The servers that answered the requests whose request line holds `marker` (for example a unique query
        string), in the load balancer's order, from its log (`option httplog`: `backend/server` on each line).
        HAProxy writes a request's line once it has sent the answer, so this waits up to `timeout_s` for one."""
        pattern = re.compile(rf" {re.escape(BACKEND)}/(\S+) ")
        deadline = time.monotonic() + timeout_s
        while True:
            found = [m.group(1) for line in self.lb_log().splitlines()
                     if marker in line and (m := pattern.search(line)) is not None]
            if found or time.monotonic() > deadline:
                return found
            time.sleep(0.02)

    def replica(self, name: str) -> Replica:
        for replica in self.replicas:
            if replica.name == name:
                return replica
        raise KeyError(f"no replica {name!r} (the replicas are {', '.join(r.name for r in self.replicas)})")

    def describe(self) -> dict[str, object]:
        return {"url": self.url, "replicas": {r.name: r.url for r in self.replicas}, "token_file": str(self.token_file),
                "database_url": self.database_url, "workdir": str(self.workdir), "haproxy_log": str(self.lb_log_path)}


# --------------------------------------------------------------------------- as a script


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="N `lightlab serve` replicas on one PostgreSQL database behind "
                                                 "HAProxy, on loopback, until Ctrl-C.")
    parser.add_argument("--replicas", type=int, default=2, help="how many replicas (default 2)")
    parser.add_argument("--port", type=int, default=0, help="the load balancer's port (default: a free one)")
    parser.add_argument("--render-workers", type=int, help="render workers per replica (default: the lab's, 2)")
    parser.add_argument("--database-url", help="a PostgreSQL database to use as it is (default: a fresh database on "
                                               "the server of LIGHTLAB_TEST_POSTGRES_URL, dropped at the end)")
    parser.add_argument("--log-level", default="info", choices=["debug", "info", "warning", "error"])
    parser.add_argument("--json", action="store_true", help="print the URLs as one JSON line")
    args = parser.parse_args(argv)

    def interrupted(signum: int, frame: types.FrameType | None) -> None:
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, interrupted)  # `kill` stops it as cleanly as Ctrl-C
    # Ctrl-C even when started in the background by a script (which starts it with SIGINT ignored)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with Topology(args.replicas, database_url=args.database_url, render_workers=args.render_workers,
                      lb_port=args.port, log_level=args.log_level) as lab:
            if args.json:
                print(json.dumps(lab.describe()), flush=True)
            else:
                print(f"load balancer: {lab.url}")
                for replica in lab.replicas:
                    print(f"replica {replica.name}: {replica.url} (log {replica.log_path})")
                print(f"instructor token: in {lab.token_file}\nhaproxy log: {lab.lb_log_path}\n"
                      "Ctrl-C stops everything.", flush=True)
            with contextlib.suppress(KeyboardInterrupt):
                while True:
                    time.sleep(3600)
    except TopologyError as exc:
        print(f"topology: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

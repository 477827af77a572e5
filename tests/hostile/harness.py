"""What the hostile corpus runs on: a real `lightlab serve` on loopback, a raw HTTP/1.1 client that sends every
byte as the case says (a Content-Length that lies, a body cut short, chunks), and the resident memory of the
server's process tree sampled while it works.

The client is written over a socket rather than httpx because httpx fixes what the corpus must get wrong: it
computes Content-Length, refuses a lying one, and stops sending at the first byte of an early 413.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lightlab.loopback import free_port, throwaway_database

TOKEN = "hostile-corpus-instructor-token-0123"
CLOSED = 0  # the status of an exchange the server ended without an answer

# Raised so that a corpus sent from one address is not throttled: the corpus is about what each request gets,
# and the 429s of the defaults have a group of their own (test_corpus.py, on a server at the defaults).
UNTHROTTLED = {
    "LIGHTLAB_CLIENT_JOBS_PER_MINUTE": "100000",
    "LIGHTLAB_CLIENT_BURST": "100000",
    "LIGHTLAB_CLIENT_CONCURRENT_JOBS": "64",
    "LIGHTLAB_AUTH_FAILURES_ALLOWED": "100000",
}


# --------------------------------------------------------------------------- the raw client


@dataclass
class Answer:
    status: int  # CLOSED: the connection ended without a status line
    headers: dict[str, str]  # lower-case names
    body: bytes
    seconds: float
    timed_out: bool = False
    note: str = ""  # what the client saw go wrong (a reset, a timeout)

    def json(self) -> Any:
        return json.loads(self.body)

    def error(self) -> dict[str, Any] | None:
        """The service's `error` object, or None when the body is not the error shape."""
        try:
            body = self.json()
        except ValueError:
            return None
        if isinstance(body, dict) and set(body) == {"error"} and isinstance(body["error"], dict):
            return body["error"]
        return None

    def message(self) -> str:
        error = self.error()
        if error is not None:
            return str(error.get("message", ""))
        return self.body[:300].decode("utf-8", "replace")


def _dechunk(data: bytes) -> bytes:
    out = bytearray()
    rest = data
    while rest:
        line, _, rest = rest.partition(b"\r\n")
        size = int(line.split(b";")[0] or b"0", 16)
        if size == 0:
            break
        out += rest[:size]
        rest = rest[size + 2:]
    return bytes(out)


def exchange(port: int, method: str, path: str, *, headers: tuple[tuple[str, str], ...] = (), body: bytes = b"",
             declared_length: str | None = None, chunked: bool = False, cut_to: int | None = None,
             timeout: float = 30.0) -> Answer:
    """One request on a fresh connection (`Connection: close`), its bytes as given; the answer and its time.

    `declared_length` is sent as the Content-Length instead of the body's; `chunked` sends the body in
    chunks of 64 KiB; `cut_to` sends only that many bytes of the body, then closes the sending side. The
    body is sent from a thread while this one reads, so an early answer (413 from the Content-Length) is
    read even while the body is still going out, before the server closes.
    """
    lines = [f"{method} {path} HTTP/1.1", f"Host: 127.0.0.1:{port}", "Connection: close"]
    lines += [f"{name}: {value}" for name, value in headers]
    if chunked:
        lines.append("Transfer-Encoding: chunked")
        step = 64 * 1024
        payload = b"".join(b"%x\r\n%s\r\n" % (len(body[i:i + step]), body[i:i + step])
                           for i in range(0, len(body), step)) + b"0\r\n\r\n"
    else:
        lines.append(f"Content-Length: {declared_length if declared_length is not None else len(body)}")
        payload = body
    if cut_to is not None:
        payload = payload[:cut_to]
    head = ("\r\n".join(lines) + "\r\n\r\n").encode("latin-1")

    started = time.monotonic()
    deadline = started + timeout
    sock = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    sent_error: list[str] = []

    def send() -> None:
        try:
            sock.sendall(head + payload)
            if cut_to is not None:
                sock.shutdown(socket.SHUT_WR)
        except OSError as exc:  # the server answered and closed before taking it all: expected for a 413
            sent_error.append(type(exc).__name__)

    sender = threading.Thread(target=send, name="hostile-send", daemon=True)
    sender.start()
    received = bytearray()
    note = ""
    timed_out = False
    try:
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                timed_out, note = True, "no complete answer before the client's timeout"
                break
            sock.settimeout(remaining)
            try:
                chunk = sock.recv(1 << 16)
            except TimeoutError:
                timed_out, note = True, "no complete answer before the client's timeout"
                break
            except OSError as exc:
                note = f"{type(exc).__name__} while reading"
                break
            if not chunk:
                break
            received += chunk
            if _complete(received):
                break
    finally:
        seconds = time.monotonic() - started
        with contextlib.suppress(OSError):
            sock.shutdown(socket.SHUT_RDWR)  # wakes the sender if it is blocked in sendall
        sock.close()
        sender.join(timeout=5)
    return _parse(bytes(received), seconds, timed_out, note)


def _complete(data: bytearray) -> bool:
    head_end = data.find(b"\r\n\r\n")
    if head_end < 0:
        return False
    head = bytes(data[:head_end]).decode("latin-1").lower()
    body = data[head_end + 4:]
    for line in head.split("\r\n")[1:]:
        name, _, value = line.partition(":")
        if name.strip() == "content-length":
            return len(body) >= int(value.strip())
        if name.strip() == "transfer-encoding" and "chunked" in value:
            return body.endswith(b"0\r\n\r\n")
    return False


def _parse(data: bytes, seconds: float, timed_out: bool, note: str) -> Answer:
    head_end = data.find(b"\r\n\r\n")
    if head_end < 0 or not data.startswith(b"HTTP/"):
        return Answer(CLOSED, {}, data, seconds, timed_out, note or ("no answer" if not data else "not HTTP"))
    head = data[:head_end].decode("latin-1").split("\r\n")
    status = int(head[0].split(" ")[1])
    headers: dict[str, str] = {}
    for line in head[1:]:
        name, _, value = line.partition(":")
        headers[name.strip().lower()] = value.strip()
    body = data[head_end + 4:]
    if "chunked" in headers.get("transfer-encoding", ""):
        body = _dechunk(body)
    return Answer(status, headers, body, seconds, timed_out, note)


# --------------------------------------------------------------------------- memory of the process tree


def _children() -> dict[int, list[int]]:
    tree: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        # the name is in parentheses and may hold spaces: the fields after the last ")" are fixed
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        tree.setdefault(ppid, []).append(int(entry))
    return tree


def tree_pids(root: int) -> list[int]:
    tree = _children()
    pids, todo = [], [root]
    while todo:
        pid = todo.pop()
        pids.append(pid)
        todo += tree.get(pid, [])
    return pids


def rss_bytes(pid: int) -> int:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def tree_rss(root: int) -> int:
    """The resident memory of `root` and every process under it (the server and its render workers)."""
    return sum(rss_bytes(pid) for pid in tree_pids(root))


class MemorySampler:
    """Samples the tree's resident memory every `interval` seconds in a thread; `peak` is the largest seen,
    `marks` the peak within each named stretch of the run (see `stretch`). The tree is walked again every
    `rescan` seconds (a worker may be replaced), its processes' RSS read at every sample."""

    def __init__(self, root: int, interval: float = 0.05, rescan: float = 0.5) -> None:
        self.root = root
        self.interval = interval
        self.rescan = rescan
        self.peak = 0
        self.current = ""
        self.marks: dict[str, int] = {}
        self._pids = tree_pids(root)
        self._scanned = time.monotonic()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="hostile-memory", daemon=True)

    def _run(self) -> None:
        while not self._stop.is_set():
            self.sample()
            self._stop.wait(self.interval)

    def sample(self) -> int:
        with self._lock:
            if time.monotonic() - self._scanned > self.rescan:
                self._pids, self._scanned = tree_pids(self.root), time.monotonic()
            value = sum(rss_bytes(pid) for pid in self._pids)
            self.peak = max(self.peak, value)
            if self.current:
                self.marks[self.current] = max(self.marks.get(self.current, 0), value)
            return value

    @contextlib.contextmanager
    def stretch(self, name: str) -> Iterator[None]:
        with self._lock:
            self.current = name
            self._pids, self._scanned = tree_pids(self.root), time.monotonic()
        self.sample()
        try:
            yield
        finally:
            self.sample()
            with self._lock:
                self.current = ""

    def __enter__(self) -> MemorySampler:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self.sample()


# --------------------------------------------------------------------------- the server


@dataclass
class Server:
    process: subprocess.Popen[bytes]
    port: int
    data_dir: Path
    log_path: Path
    limits: dict[str, Any] = field(default_factory=dict)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def log(self) -> str:
        try:
            return self.log_path.read_text(errors="replace")
        except OSError:
            return ""


@contextlib.contextmanager
def serve(tmp: Path, *, database_url: str | None = None, env: Mapping[str, str] | None = None,
          workers: int = 2) -> Iterator[Server]:
    """`lightlab serve` as a subprocess on a free loopback port, the instructor token through
    LIGHTLAB_INSTRUCTOR_TOKEN, its output in `tmp/server.log`; stopped with SIGINT (SIGKILL if it hangs)."""
    port = free_port()
    data_dir = tmp / "data"
    log_path = tmp / "server.log"
    child_env = {k: v for k, v in os.environ.items()
                 if not k.startswith("LIGHTLAB_") and k != "DATABASE_URL"}
    child_env["LIGHTLAB_INSTRUCTOR_TOKEN"] = TOKEN
    if database_url is not None:
        child_env["DATABASE_URL"] = database_url
    child_env.update(env or {})
    with log_path.open("wb") as log:
        process = subprocess.Popen(
            [sys.executable, "-m", "lightlab.cli", "serve", "--port", str(port), "--data-dir", str(data_dir),
             "--render-workers", str(workers), "--log-level", "warning"],
            stdout=log, stderr=subprocess.STDOUT, env=child_env, start_new_session=True)
    server = Server(process, port, data_dir, log_path)
    try:
        deadline = time.monotonic() + 90
        while True:
            if process.poll() is not None:
                raise RuntimeError(f"lightlab serve exited with {process.returncode}:\n{server.log()}")
            if time.monotonic() > deadline:
                raise RuntimeError(f"lightlab serve did not answer /api/health in 90 s:\n{server.log()}")
            try:
                health = exchange(port, "GET", "/api/health", timeout=5)
            except OSError:
                time.sleep(0.2)
                continue
            if health.status == 200:
                server.limits = dict(health.json().get("limits", {}))
                break
            time.sleep(0.2)
        yield server
    finally:
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(timeout=10)


@contextlib.contextmanager
def postgres_database(server_url: str) -> Iterator[str]:
    """A fresh database on the PostgreSQL server at `server_url` (LIGHTLAB_TEST_POSTGRES_URL), dropped after."""
    with throwaway_database(server_url, "lightlab_hostile") as url:
        yield url

"""The instructor token: where it comes from, how it is kept, and how wrong guesses are slowed.

A token is given (`LIGHTLAB_INSTRUCTOR_TOKEN`, or `lightlab serve --token-file PATH`), or else one is
generated once into `<data_dir>/instructor-token` (mode 0600) and read from there at every later
start, so that it never has to be printed where logs keep it. `AuthFailures` counts wrong tokens per
client so that guessing costs time. Pure Python: the API wires it in.
"""

from __future__ import annotations

import contextlib
import math
import os
import secrets
import threading
import time
from collections import OrderedDict, deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

MIN_TOKEN_LENGTH = 16
# Far above any real token, far below what would cost memory; also bounds what --token-file reads.
MAX_TOKEN_LENGTH = 4096
TOKEN_FILE_NAME = "instructor-token"
ALLOWED = (f"{MIN_TOKEN_LENGTH} to {MAX_TOKEN_LENGTH} visible ASCII characters "
           "(letters, digits, punctuation; no spaces)")


class TokenError(ValueError):
    """A token, or the file that holds one, that cannot be used; the message says where and what is allowed."""


def check_token(token: str, source: str) -> str:
    """`token` when it may be the instructor token, else `TokenError` naming `source` (where it came from).

    Visible ASCII only: an HTTP header cannot carry a newline, strips spaces at its ends, and is not
    reliably decoded beyond ASCII, so such a token could never be sent back.
    """
    if len(token) < MIN_TOKEN_LENGTH:
        raise TokenError(f"{source}: the instructor token has {len(token)} characters, too few to resist "
                         f"guessing; allowed: {ALLOWED} (for example the output of "
                         "`python3 -c 'import secrets; print(secrets.token_urlsafe(32))'`)")
    if len(token) > MAX_TOKEN_LENGTH:
        raise TokenError(f"{source}: the instructor token has {len(token)} characters; allowed: {ALLOWED}")
    bad = next((c for c in token if not "!" <= c <= "~"), None)
    if bad is not None:
        raise TokenError(f"{source}: the instructor token contains {bad!r} at position {token.index(bad)}; "
                         f"allowed: {ALLOWED}")
    return token


def read_token_file(path: Path) -> str:
    """The token kept in `path` (one trailing newline removed), or `TokenError` naming the file."""
    try:
        with path.open("rb") as f:
            data = f.read(MAX_TOKEN_LENGTH + 3)  # the token, "\r\n", and one byte to tell that it is longer
    except OSError as exc:
        raise TokenError(f"cannot read the instructor token from {path}: {exc.strerror or exc}") from None
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError:
        raise TokenError(f"{path}: not a token (it holds bytes beyond ASCII); allowed: {ALLOWED}") from None
    if text.endswith("\n"):
        text = text[:-2] if text.endswith("\r\n") else text[:-1]
    if not text:
        raise TokenError(f"{path}: the file is empty; write the instructor token in it ({ALLOWED})")
    return check_token(text, str(path))


def resolve_instructor_token(given: str | None, data_dir: Path) -> tuple[str, Path | None]:
    """The instructor token and the file it is kept in (None when it was given).

    `given` (from the settings) is checked; without one, the token of `<data_dir>/instructor-token`,
    which is created (mode 0600) at the first start. A bad token or an unreadable file is `TokenError`.
    """
    if given is not None:
        return check_token(given, "the instructor token given (LIGHTLAB_INSTRUCTOR_TOKEN or --token-file)"), None
    path = (data_dir / TOKEN_FILE_NAME).absolute()
    if not path.exists():
        _create_token_file(path)
    try:
        return read_token_file(path), path
    except TokenError as exc:
        raise TokenError(f"{exc} (the file of the generated token: delete it to have a new one made at the "
                         "next start, or give a token with LIGHTLAB_INSTRUCTOR_TOKEN or --token-file)") from None


def _create_token_file(path: Path) -> None:
    """Writes a new token to `path` unless another process has just done so; never a half-written file."""
    token = secrets.token_urlsafe(32)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.partial")
        # O_EXCL and the mode at creation: the token is never readable by others, not even for a moment.
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        try:
            try:
                os.write(fd, (token + "\n").encode("ascii"))
                os.fsync(fd)
            finally:
                os.close(fd)
            try:
                os.link(tmp, path)  # fails if the file exists: a lab started at the same moment keeps its token
            except FileExistsError:
                pass
            except OSError:  # a file system without hard links
                os.replace(tmp, path)
        finally:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        _fsync_dir(path.parent)
    except OSError as exc:
        raise TokenError(f"cannot write the generated instructor token to {path}: {exc.strerror or exc} "
                         "(make the data folder writable, or give a token with LIGHTLAB_INSTRUCTOR_TOKEN "
                         "or --token-file)") from None


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return  # not every platform opens folders; the file itself was synced
    try:
        with contextlib.suppress(OSError):
            os.fsync(fd)
    finally:
        os.close(fd)


def retry_after(wait_s: float) -> str:
    """The `Retry-After` header's value for a wait: whole seconds, at least 1."""
    return str(max(1, math.ceil(wait_s)))


@dataclass
class _Client:
    failures: deque[float]  # times of the recent wrong tokens, at most `allowed`
    blocked_until: float = 0.0
    bursts: int = 0  # bursts of `allowed` failures so far: each doubles the next wait
    last_failure: float = 0.0


class AuthFailures:
    """Wrong instructor tokens per client (the peer address): `allowed` per `window_s`, then a wait.

    The `allowed`-th wrong token within `window_s` starts a wait of `window_s`; each further burst
    doubles it, up to `max_wait_s` (default 15 windows). A client quiet for `max_wait_s` after its
    wait is forgotten, and so is one that gives the right token. At most `max_clients` are
    remembered (the least recently failing are dropped first), so a flood of addresses costs
    bounded memory.
    """

    def __init__(self, allowed: int = 5, window_s: float = 60.0, *, max_clients: int = 10_000,
                 max_wait_s: float | None = None, clock: Callable[[], float] = time.monotonic) -> None:
        if max_wait_s is None:
            max_wait_s = 15 * window_s
        if allowed < 1:
            raise ValueError(f"allowed: must be at least 1 (got {allowed})")
        if not window_s > 0:
            raise ValueError(f"window_s: must be > 0 (got {window_s})")
        if max_clients < 1:
            raise ValueError(f"max_clients: must be at least 1 (got {max_clients})")
        if not max_wait_s >= window_s:
            raise ValueError(f"max_wait_s: must be at least window_s ({window_s}) (got {max_wait_s})")
        self.allowed = allowed
        self.window_s = window_s
        self.max_clients = max_clients
        self.max_wait_s = max_wait_s
        self._clock = clock
        self._clients: OrderedDict[str, _Client] = OrderedDict()
        self._lock = threading.Lock()

    def __len__(self) -> int:
        with self._lock:
            return len(self._clients)

    def check(self, client: str) -> float | None:
        """Seconds `client` must wait before its token is looked at (answer 429 with Retry-After), or None."""
        with self._lock:
            record = self._clients.get(client)
            if record is None:
                return None
            now = self._clock()
            if record.blocked_until > now:
                return record.blocked_until - now
            if self._forgettable(record, now):
                del self._clients[client]
            return None

    def failed(self, client: str) -> None:
        """`client` gave a wrong token."""
        with self._lock:
            now = self._clock()
            record = self._clients.get(client)
            if record is None or self._forgettable(record, now):
                record = _Client(failures=deque(maxlen=self.allowed))
                self._clients[client] = record
                while len(self._clients) > self.max_clients:
                    self._clients.popitem(last=False)
            self._clients.move_to_end(client)
            record.last_failure = now
            if record.blocked_until > now:
                return  # a request that slipped past check() while the wait began: already counted
            while record.failures and record.failures[0] <= now - self.window_s:
                record.failures.popleft()
            record.failures.append(now)
            if len(record.failures) >= self.allowed:
                record.bursts += 1
                record.blocked_until = now + min(self.max_wait_s, self.window_s * 2 ** min(record.bursts - 1, 32))
                record.failures.clear()  # after the wait, `allowed` more tries

    def succeeded(self, client: str) -> None:
        """`client` gave the right token: its failures are forgotten."""
        with self._lock:
            self._clients.pop(client, None)

    def _forgettable(self, record: _Client, now: float) -> bool:
        """Nothing about this client matters any more: no wait, and quiet long enough since."""
        if record.blocked_until > now:
            return False
        if record.bursts:
            return now - max(record.blocked_until, record.last_failure) >= self.max_wait_s
        return not record.failures or record.failures[-1] <= now - self.window_s

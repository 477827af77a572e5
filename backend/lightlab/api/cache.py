"""The render cache: PNGs keyed by a hash of the canonical scene and the renderer.

The key is the sha256 of the validated scene dumped as JSON with sorted keys (so whitespace, key
order, `1` against `1.0` and left-out defaults do not matter), of the renderer's name and of the
lab's version. It doubles as the ETag. The cache is a bounded LRU (by entries and by bytes), and
renders of one key that are asked for while the first is still running wait for that one instead
of starting their own: a class opening one preset at once costs one render.
"""

from __future__ import annotations

import concurrent.futures
import hashlib
import json
import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import Any

from .. import __version__
from ..scene import Scene


def canonical_json(scene: Scene) -> str:
    """The validated scene as JSON with sorted keys and every default filled in."""
    return json.dumps(scene.model_dump(mode="json"), sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def cache_key(canonical: str, renderer: str) -> str:
    digest = hashlib.sha256()
    for part in (f"lightlab {__version__}", renderer, canonical):
        digest.update(part.encode())
        digest.update(b"\0")
    return digest.hexdigest()


def etag_matches(if_none_match: str | None, etag: str) -> bool:
    """RFC 9110 If-None-Match (weak comparison): `*`, or any listed tag equal to `etag`."""
    if not if_none_match:
        return False
    wanted = etag.removeprefix("W/")
    for tag in if_none_match.split(","):
        tag = tag.strip()
        if tag == "*" or tag.removeprefix("W/") == wanted:
            return True
    return False


class RenderCache:
    """A thread-safe LRU of bytes with single-flight creation."""

    def __init__(self, *, max_bytes: int, max_entries: int) -> None:
        self.max_bytes = max_bytes
        self.max_entries = max_entries
        self._lock = threading.Lock()
        self._items: OrderedDict[str, bytes] = OrderedDict()
        self._bytes = 0
        self._inflight: dict[str, concurrent.futures.Future[Any]] = {}
        self._waiters: dict[str, int] = {}
        self.hits = 0
        self.misses = 0

    def get(self, key: str) -> bytes | None:
        with self._lock:
            value = self._items.get(key)
            if value is not None:
                self._items.move_to_end(key)
                self.hits += 1
            return value

    def has(self, key: str) -> bool:
        """Whether `key` is cached (counted neither as a hit nor as a miss)."""
        with self._lock:
            return key in self._items

    def put(self, key: str, value: bytes) -> None:
        with self._lock:
            self._put_locked(key, value)

    def _put_locked(self, key: str, value: bytes) -> None:
        if len(value) > self.max_bytes or self.max_entries == 0:
            return
        old = self._items.pop(key, None)
        if old is not None:
            self._bytes -= len(old)
        self._items[key] = value
        self._bytes += len(value)
        while self._items and (self._bytes > self.max_bytes or len(self._items) > self.max_entries):
            _, evicted = self._items.popitem(last=False)
            self._bytes -= len(evicted)

    def lookup_or_start(self, key: str, start: Callable[[], concurrent.futures.Future[Any]]
                        ) -> tuple[bytes | None, concurrent.futures.Future[Any] | None, bool]:
        """(value, None, True) for a cached value; else (None, future, joined): the render of `key` in
        flight, which this caller joined, or the one `start()` began (`joined` False).

        `start` runs once per key at a time; its errors reach every caller waiting for it and are not
        cached. Each caller that gets a future is counted until it calls `leave(key)`.
        """
        with self._lock:
            value = self._items.get(key)
            if value is not None:
                self._items.move_to_end(key)
                self.hits += 1
                return value, None, True
            future = self._inflight.get(key)
            joined = future is not None
            if future is None:
                self.misses += 1
                future = start()  # may raise (a saturated pool): nothing is registered then
                self._inflight[key] = future
            self._waiters[key] = self._waiters.get(key, 0) + 1
        if not joined:  # outside the lock: a future already done runs the callback at once
            future.add_done_callback(lambda f: self._finished(key, f))
        return None, future, joined

    def leave(self, key: str) -> bool:
        """A caller of `lookup_or_start` stops waiting; True when it was the last one and the render was
        still running (it is forgotten then, so that the next caller starts afresh: cancel it)."""
        with self._lock:
            left = self._waiters.get(key, 0) - 1
            if left > 0:
                self._waiters[key] = left
                return False
            self._waiters.pop(key, None)
            future = self._inflight.get(key)
            if future is None or future.done():
                return False
            del self._inflight[key]
            return True

    def _finished(self, key: str, future: concurrent.futures.Future[Any]) -> None:
        # One lock for both, the value first: a request never finds neither the value nor the render.
        ok = not future.cancelled() and future.exception() is None
        with self._lock:
            if ok:
                self._put_locked(key, future.result())
            if self._inflight.get(key) is future:
                del self._inflight[key]

    def stats(self) -> dict[str, int]:
        with self._lock:
            return {"entries": len(self._items), "bytes": self._bytes, "hits": self.hits, "misses": self.misses,
                    "in_flight": len(self._inflight)}

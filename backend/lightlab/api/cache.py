"""The render cache: PNGs keyed by a hash of the canonical scene and the renderer.

The key is the sha256 of the validated scene dumped as JSON with sorted keys (so whitespace, key
order, `1` against `1.0` and left-out defaults do not matter), of the renderer's name and of the
lab's version. It doubles as the ETag. The cache is a bounded LRU (by entries and by bytes), and
renders of one key that are asked for while the first is still running wait for that one instead
of starting their own: a class opening one preset at once costs one render.
"""

from __future__ import annotations

import asyncio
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
        self.hits = 0
        self.misses = 0

    def get(self, key: str) -> bytes | None:
        with self._lock:
            value = self._items.get(key)
            if value is not None:
                self._items.move_to_end(key)
                self.hits += 1
            return value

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

    async def get_or_create(self, key: str,
                            start: Callable[[], concurrent.futures.Future[Any]]) -> tuple[bytes, bool]:
        """The cached value, or the one `start()` makes (shared with every caller asking meanwhile).

        `start` runs once per key at a time; its errors reach every caller waiting for it and are
        not cached. Answers (value, hit) where `hit` is true when no new work was started.
        """
        with self._lock:
            value = self._items.get(key)
            if value is not None:
                self._items.move_to_end(key)
                self.hits += 1
                return value, True
            future = self._inflight.get(key)
            joined = future is not None
            if future is None:
                self.misses += 1
                future = start()  # may raise (a saturated pool): nothing is registered then
                self._inflight[key] = future
        if not joined:  # outside the lock: a future already done runs the callback at once
            future.add_done_callback(lambda f: self._finished(key, f))
        result = await asyncio.shield(asyncio.wrap_future(future))
        assert isinstance(result, bytes)
        return result, joined

    def _finished(self, key: str, future: concurrent.futures.Future[Any]) -> None:
        # One lock for both, the value first: a request never finds neither the value nor the render.
        ok = not future.cancelled() and future.exception() is None
        with self._lock:
            if ok:
                self._put_locked(key, future.result())
            self._inflight.pop(key, None)

    def stats(self) -> dict[str, int]:
        with self._lock:
            return {"entries": len(self._items), "bytes": self._bytes, "hits": self.hits, "misses": self.misses,
                    "in_flight": len(self._inflight)}

"""Per-client limits on the render pool: a rate (token bucket) and a number of jobs at once; and who the
client of a request is, behind the load balancers the lab trusts.

The pool's own admission (workers + queue, then 503) protects the machine; these protect the other
clients from one that sends job after job. A client is its peer address. Only work handed to the
pool counts: a cache hit, or a request that joins a render already running, is free. Memory is
bounded: at most `max_clients` clients are remembered, the least recently seen forgotten first
(a forgotten client starts again with a full bucket, which is the generous side to err on).
"""

from __future__ import annotations

import ipaddress
import math
import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass


class ClientLimitError(Exception):
    """A client over its rate or its number of jobs at once: answered 429 with Retry-After."""

    def __init__(self, retry_after_s: int, message: str) -> None:
        super().__init__(message)
        self.retry_after_s = retry_after_s
        self.message = message


@dataclass
class _Client:
    tokens: float
    refilled: float
    running: int = 0


class ClientLimiter:
    """`admit(client)` before a job starts and the `release` it answers when the job is over."""

    def __init__(self, *, per_minute: float, burst: int, concurrent: int, max_clients: int = 10_000,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.rate_per_s = per_minute / 60.0
        self.burst = burst
        self.concurrent = concurrent
        self.max_clients = max_clients
        self.clock = clock
        self._clients: OrderedDict[str, _Client] = OrderedDict()
        self._lock = threading.Lock()
        self.refused = 0

    def admit(self, client: str) -> Callable[[], None]:
        """Count one job of `client`; raises `ClientLimitError` (and counts nothing) past a limit."""
        now = self.clock()
        with self._lock:
            state = self._clients.get(client)
            if state is None:
                state = _Client(tokens=float(self.burst), refilled=now)
                self._clients[client] = state
                while len(self._clients) > self.max_clients:
                    oldest, dropped = next(iter(self._clients.items()))
                    if dropped.running:  # never forget a client with jobs out: its release must find it
                        self._clients.move_to_end(oldest)
                        break
                    self._clients.popitem(last=False)
            self._clients.move_to_end(client)
            state.tokens = min(float(self.burst), state.tokens + (now - state.refilled) * self.rate_per_s)
            state.refilled = now
            if state.running >= self.concurrent:
                self.refused += 1
                raise ClientLimitError(2, f"this client already has {state.running} render jobs running or waiting "
                                          f"(at most {self.concurrent} at once); wait for one to finish")
            if state.tokens < 1.0:
                self.refused += 1
                wait = math.ceil((1.0 - state.tokens) / self.rate_per_s)
                raise ClientLimitError(max(1, wait), f"this client has started more than "
                                       f"{self.rate_per_s * 60:g} render jobs a minute (bursts of "
                                       f"{self.burst}); try again in {max(1, wait)} s")
            state.tokens -= 1.0
            state.running += 1
        released = False

        def release() -> None:
            nonlocal released
            with self._lock:
                if released:
                    return
                released = True
                held = self._clients.get(client)
                if held is not None and held.running > 0:
                    held.running -= 1

        return release

    def stats(self) -> dict[str, int]:
        with self._lock:
            return {"clients": len(self._clients), "running": sum(c.running for c in self._clients.values()),
                    "refused": self.refused}


class ClientAddresses:
    """The client a request counts against: its peer address, or, when the peer is a trusted proxy (a load
    balancer), the rightmost address of X-Forwarded-For that is not a trusted proxy. The entries left of
    it are the client's own to write, so they are never believed: a client cannot choose its address."""

    def __init__(self, trusted: list[str]) -> None:
        self.networks = [ipaddress.ip_network(item, strict=False) for item in trusted]

    def trusted(self, host: str) -> bool:
        try:
            address = ipaddress.ip_address(host)
        except ValueError:
            return False
        return any(address in network for network in self.networks)

    def of(self, peer: str | None, forwarded_for: list[str]) -> str:
        if peer is None:
            return "unknown"
        if not self.networks or not self.trusted(peer):
            return peer
        hops = [hop.strip() for header in forwarded_for for hop in header.split(",") if hop.strip()]
        for hop in reversed(hops):
            if not self.trusted(hop):
                return hop[:64]  # what a trusted proxy wrote: an address (cut short all the same)
        return peer

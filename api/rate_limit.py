"""A token bucket per client: each client may send ``rate`` requests a second, ``burst`` at once.

The classic token bucket (RFC 2697's single-rate meter, without its colours): a client's bucket
holds up to ``burst`` tokens, refills at ``rate`` tokens a second, and each request takes one; a
request that finds no token is refused with the seconds until the next one, which the service
sends as ``Retry-After`` (RFC 9110, section 10.2.3). Buckets live in this process (one per uvicorn
worker) and the least recently seen clients are forgotten past ``clients`` of them, so memory
stays bounded whatever the number of addresses; a forgotten client starts with a full bucket.
The limiter is called from the event loop only, so it needs no lock.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from collections.abc import Callable


class RateLimiter:
    """Admit or refuse one request of a client; say how long a refused one should wait."""

    def __init__(
        self, rate: float, burst: int, clients: int = 10_000, clock: Callable[[], float] = time.monotonic
    ) -> None:
        if rate <= 0 or burst < 1:
            raise ValueError("a rate limit needs rate > 0 and burst >= 1")
        self.rate = rate
        self.burst = burst
        self.clients = clients
        self._clock = clock
        self._buckets: OrderedDict[str, tuple[float, float]] = OrderedDict()  # tokens, when counted

    def wait(self, client: str) -> float:
        """Take a token of ``client``'s bucket and return 0, or return the seconds until there is one."""
        now = self._clock()
        tokens, then = self._buckets.pop(client, (float(self.burst), now))
        tokens = min(float(self.burst), tokens + (now - then) * self.rate)
        wait = 0.0
        if tokens >= 1.0:
            tokens -= 1.0
        else:
            wait = (1.0 - tokens) / self.rate
        self._buckets[client] = (tokens, now)  # the most recently seen client goes last
        if len(self._buckets) > self.clients:
            self._buckets.popitem(last=False)
        return wait

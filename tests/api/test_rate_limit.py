"""The token bucket: a burst at once, then the rate; refused requests learn how long to wait."""

from __future__ import annotations

import pytest

from api.rate_limit import RateLimiter


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_a_burst_is_admitted_then_the_rate_holds() -> None:
    clock = Clock()
    limiter = RateLimiter(rate=2.0, burst=3, clock=clock)
    assert [limiter.wait("a") for _ in range(3)] == [0.0, 0.0, 0.0]
    assert limiter.wait("a") == pytest.approx(0.5)
    clock.now += 0.5
    assert limiter.wait("a") == 0.0
    assert limiter.wait("a") == pytest.approx(0.5)


def test_a_refused_request_takes_no_token() -> None:
    clock = Clock()
    limiter = RateLimiter(rate=1.0, burst=1, clock=clock)
    assert limiter.wait("a") == 0.0
    assert limiter.wait("a") == pytest.approx(1.0)
    clock.now += 0.5
    assert limiter.wait("a") == pytest.approx(0.5)  # half a token came back, none was spent


def test_clients_have_buckets_of_their_own() -> None:
    limiter = RateLimiter(rate=1.0, burst=1, clock=Clock())
    assert limiter.wait("a") == 0.0 and limiter.wait("b") == 0.0
    assert limiter.wait("a") > 0 and limiter.wait("b") > 0


def test_a_bucket_never_holds_more_than_the_burst() -> None:
    clock = Clock()
    limiter = RateLimiter(rate=10.0, burst=2, clock=clock)
    limiter.wait("a")
    clock.now += 3600
    assert [limiter.wait("a") > 0 for _ in range(3)] == [False, False, True]


def test_memory_is_bounded_by_forgetting_the_least_recent_client() -> None:
    limiter = RateLimiter(rate=1.0, burst=1, clients=2, clock=Clock())
    for client in ("a", "b", "c"):
        limiter.wait(client)
    assert limiter.wait("a") == 0.0  # forgotten: a full bucket again
    assert limiter.wait("c") > 0


@pytest.mark.parametrize(("rate", "burst"), [(0.0, 1), (-1.0, 1), (1.0, 0)])
def test_a_limit_needs_a_positive_rate_and_burst(rate: float, burst: int) -> None:
    with pytest.raises(ValueError, match="rate"):
        RateLimiter(rate=rate, burst=burst)

"""The api bench's PDDL rows: small problems under load, and small requests beside a grounding bomb.

The small problem is one screw of the disassembly domain (fast-downward); the bomb is
``tests/api/data/bomb-*.pddl`` (six parameters over 40 objects: grounding explodes), sent to
pyperplan, whose compilation grounds it, with a short time limit. While the bomb is in flight
small requests and ``/healthz`` are timed: a bomb must cost its own worker, not the service.
"""

from __future__ import annotations

import asyncio
import json
import time
from pathlib import Path
from typing import Any

from api.bench.bench_row import BenchRow
from api.bench.loopback_client import LoopbackClient
from api.bench.percentile import percentile

ROOT = Path(__file__).parents[2]
DATA = ROOT / "tests" / "api" / "data"
SMALL_PROBLEM = (
    "(define (problem one) (:domain unfasten-disassembly) (:objects s1 - fastener)"
    " (:init (is-screw s1) (turns nut-runner s1) (mounted nut-runner) (hand-empty) (tool-idle))"
    " (:goal (done s1)))"
)
SMALL_CASE = "small PDDL (fast-downward) · 8 clients"
BOMB_CASE = "small PDDL (fast-downward) · 2 clients, bomb in flight"
HEALTH_CASE = "/healthz · bomb in flight"
BOMB_LIMIT = 6.0


def small_pddl_request(engine: str = "fast-downward") -> dict[str, Any]:
    """Return a plan request for the one-screw disassembly problem."""
    domain = (ROOT / "domain" / "disassembly.pddl").read_text()
    return {"kind": "pddl", "domain": domain, "problem": SMALL_PROBLEM, "options": {"engine": engine}}


def bomb_request(time_limit: float = BOMB_LIMIT) -> dict[str, Any]:
    """Return the grounding bomb as a pyperplan plan request with ``time_limit`` seconds."""
    return {
        "kind": "pddl",
        "domain": (DATA / "bomb-domain.pddl").read_text(),
        "problem": (DATA / "bomb-problem.pddl").read_text(),
        "options": {"engine": "pyperplan", "time_limit": time_limit},
    }


def _address(base: str) -> tuple[str, int]:
    host, port = base.removeprefix("http://").rsplit(":", 1)
    return host, int(port)


async def post_load(
    base: str, body: dict[str, Any], clients: int, seconds: float
) -> tuple[list[float], int]:
    """Post ``body`` to /v1/plans from ``clients`` loopback clients for ``seconds``: latencies, errors."""
    latencies: list[float] = []
    errors = 0
    payload = json.dumps(body).encode()
    deadline = time.perf_counter() + seconds

    async def one_client() -> None:
        nonlocal errors
        async with LoopbackClient(*_address(base)) as client:
            while time.perf_counter() < deadline:
                start = time.perf_counter()
                status, answer = await client.post("/v1/plans", payload)
                latencies.append(time.perf_counter() - start)
                if status != 200 or b'"solved":true' not in answer:
                    errors += 1

    await asyncio.gather(*(one_client() for _ in range(clients)))
    return latencies, errors


async def _health(base: str, seconds: float) -> list[float]:
    latencies: list[float] = []
    deadline = time.perf_counter() + seconds
    async with LoopbackClient(*_address(base)) as client:
        while time.perf_counter() < deadline:
            start = time.perf_counter()
            await asyncio.wait_for(client.get("/healthz"), timeout=seconds + 30)
            latencies.append(time.perf_counter() - start)
            await asyncio.sleep(0.02)
    return latencies


async def _beside_bomb(base: str, seconds: float) -> tuple[list[float], int, list[float], int]:
    """Send the bomb, then time small requests and /healthz while it is in flight."""
    async with LoopbackClient(*_address(base)) as bomber:
        bomb = asyncio.create_task(bomber.post("/v1/plans", json.dumps(bomb_request()).encode()))
        await asyncio.sleep(0.5)  # let it reach the planner
        (small, errors), health = await asyncio.gather(
            post_load(base, small_pddl_request(), 2, seconds), _health(base, seconds)
        )
        try:
            status, _ = await asyncio.wait_for(bomb, timeout=120)
        except TimeoutError:
            status = 0
    return small, errors, health, status


def pddl_rows(base: str, seconds: float) -> list[BenchRow]:
    """Measure small PDDL requests at 8 clients, then small requests and /healthz beside a bomb."""
    asyncio.run(post_load(base, small_pddl_request(), 2, 1.0))  # warm workers and connections
    start = time.perf_counter()
    latencies, errors = asyncio.run(post_load(base, small_pddl_request(), 8, seconds))
    elapsed = time.perf_counter() - start
    rows = [
        BenchRow("requests", SMALL_CASE, len(latencies), "requests", detail=f"in {elapsed:.2f} s"),
        BenchRow("errors", SMALL_CASE, errors, "requests", 0.0, detail="not 200 or not solved"),
        BenchRow("requests/s", SMALL_CASE, len(latencies) / elapsed, "1/s", 8.0, at_least=True),
        BenchRow("p99 latency", SMALL_CASE, percentile(latencies, 0.99) * 1000, "ms"),
    ]
    small, errors, health, bomb_status = asyncio.run(_beside_bomb(base, seconds))
    detail = f"bomb: pyperplan, time limit {BOMB_LIMIT:g} s, answered {bomb_status or 'nothing'}"
    rows += [
        BenchRow("requests", BOMB_CASE, len(small), "requests", detail=detail),
        BenchRow("errors", BOMB_CASE, errors, "requests", 0.0, detail="not 200 or not solved"),
        BenchRow("p99 latency", BOMB_CASE, percentile(small, 0.99) * 1000 if small else 0.0, "ms", 2000.0),
        BenchRow("p99 latency", HEALTH_CASE, percentile(health, 0.99) * 1000 if health else 0.0, "ms", 50.0),
        BenchRow("max latency", HEALTH_CASE, max(health, default=0.0) * 1000, "ms"),
    ]
    return rows

"""The service bench: plan requests per second and latency on loopback vs in-process planning.

A real server process (uvicorn with ``--workers N``, on a throw-away SQLite or PostgreSQL store)
answers plan requests for a 4- and a 16-fastener state from 1, 8 and 32 concurrent clients (then
the store rows of :mod:`api.bench.api_store` and the PDDL rows of :mod:`api.bench.api_pddl`);
the same state requests are planned
in-process by :class:`~api.plan_service.PlanService`, and the overhead ratio is the service's
median latency over the in-process median.
"""

from __future__ import annotations

import asyncio
import statistics
import time
from collections.abc import Sequence
from typing import Any

from api.bench.api_pddl import pddl_rows, post_load
from api.bench.api_store import store_rows
from api.bench.bench_database import bench_database
from api.bench.bench_row import BenchRow
from api.bench.percentile import percentile
from api.bench.report import BenchReport, Progress
from api.bench.server_process import server_process
from api.plan_service import PlanService
from api.schemas.plans import StatePlanCreate

CLIENTS = (1, 8, 32)
SIZES = (4, 16)
TARGETS = (
    "targets (with --workers 2): ≥ 500 req/s and p99 ≤ 50 ms at 8 clients for 4 fasteners, ≥ 300 req/s"
    " for 16; service overhead ≤ 2× in-process at the median (the 1-client rows; with more clients the"
    " ratio includes queueing behind the others)"
)
# (fasteners, clients) -> (requests/s at least, p99 ms at most) of the rows the targets are set for
LOADED = {(4, 8): (500.0, 50.0), (16, 8): (300.0, None)}
REQUESTS = "requests"
ERRORS = "errors"
RATE = "requests/s"
P50 = "p50 latency"
P99 = "p99 latency"
IN_PROCESS = "in-process p50 latency"
OVERHEAD = "p50 / in-process"


def case(fasteners: int, clients: int) -> str:
    """Return the case label of ``clients`` concurrent clients planning a ``fasteners`` state."""
    return f"{fasteners} fasteners · {clients} clients"


def state_request(fasteners: int) -> dict[str, Any]:
    """Return a plan request for a pack of ``fasteners`` (every 4th a nut, every 5th obstructed)."""
    kinds = {f"f{i + 1}": "nut" if i % 4 == 3 else "screw" for i in range(fasteners)}
    facts: list[str] = ["(mounted nut-runner)", "(hand-empty)", "(tool-idle)"]
    obstacles = [f"o{i + 1}" for i in range(fasteners) if i % 5 == 4]
    for obstacle in obstacles:
        target = f"f{obstacle[1:]}"
        facts += [f"(located {target})", f"(obstructs {obstacle} {target})"]
    return {"kind": "state", "state": {"fasteners": kinds, "obstacles": obstacles, "facts": facts}}


def in_process_p50(body: dict[str, Any], repeats: int = 200) -> float:
    """Return the median seconds of planning ``body`` in-process (template cache warm)."""
    service = PlanService(time_cap=30.0)
    request = StatePlanCreate.model_validate(body)
    service.plan_state(request)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        service.plan_state(request)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def run_api_bench(
    clients: Sequence[int] = CLIENTS,
    sizes: Sequence[int] = SIZES,
    seconds: float = 3.0,
    workers: int = 1,
    progress: Progress | None = None,
    pddl: bool = True,
    database: str = "sqlite",
) -> BenchReport:
    """Measure every size × concurrency against one server, then the store and PDDL rows.

    ``database`` is the server's store (:func:`~api.bench.bench_database.bench_database`):
    plan requests do not touch it; the store rows read seeded runs from it.
    """
    rows: list[BenchRow] = []
    with bench_database(database) as url, server_process(workers, url) as base:
        for size in sizes:
            body = state_request(size)
            baseline = in_process_p50(body)
            asyncio.run(post_load(base, body, 2, 0.5))  # warm the server's template cache and connections
            for count in clients:
                if progress is not None:
                    progress(case(size, count))
                start = time.perf_counter()
                latencies, errors = asyncio.run(post_load(base, body, count, seconds))
                elapsed = time.perf_counter() - start
                rows += _rows(size, count, latencies, errors, elapsed, baseline)
        backend = "PostgreSQL" if url.startswith("postgresql") else "SQLite"
        if progress is not None:
            progress(f"run store reads on {backend}")
        rows += store_rows(base, url, backend, seconds)
        if pddl:
            if progress is not None:
                progress("small PDDL problems and a bomb")
            rows += pddl_rows(base, seconds)
    processes = f"{workers} server process" + ("es" if workers > 1 else "")
    title = f"unfasten bench api (loopback, {processes}, {backend} store, {seconds:g} s per row)"
    return BenchReport("api", title, tuple(rows), TARGETS)


def _rows(
    size: int, count: int, latencies: list[float], errors: int, elapsed: float, baseline: float
) -> list[BenchRow]:
    label, p50 = case(size, count), statistics.median(latencies)
    rate_target, p99_target = LOADED.get((size, count), (None, None))
    return [
        BenchRow(REQUESTS, label, len(latencies), "requests", detail=f"in {elapsed:.2f} s"),
        BenchRow(ERRORS, label, errors, "requests", 0.0, detail="not 200 or not solved"),
        BenchRow(RATE, label, len(latencies) / elapsed, "1/s", rate_target, at_least=True),
        BenchRow(P50, label, p50 * 1000, "ms"),
        BenchRow(P99, label, percentile(latencies, 0.99) * 1000, "ms", p99_target),
        BenchRow(IN_PROCESS, label, baseline * 1000, "ms", detail="PlanService.plan_state, cache warm"),
        BenchRow(OVERHEAD, label, p50 / baseline, "×", 2.0 if count == 1 else None),
    ]

"""The api bench's store rows: reads of the run store under load, on SQLite or PostgreSQL.

The server's store is seeded with finished runs (each with a few events), then loopback
clients read ``GET /v1/runs`` (a page of 20, newest first) and ``GET /v1/runs/{id}`` as fast
as the server answers. Plan requests never touch the store; these rows are where the
database, and ``serve --workers N`` on it, shows.
"""

from __future__ import annotations

import asyncio
import time

from api.bench.bench_row import BenchRow
from api.bench.loopback_client import LoopbackClient
from api.bench.percentile import percentile
from api.storage.database import make_engine
from api.storage.records import RunStatus
from api.storage.run_store import RunStore

SEEDED_RUNS = 200
EVENTS_PER_RUN = 5
CLIENTS = 8
PAGE = "/v1/runs?limit=20"


def seed_runs(database_url: str, runs: int = SEEDED_RUNS) -> list[str]:
    """Store ``runs`` finished runs (the server has migrated the store); return their ids."""
    engine = make_engine(database_url)
    store = RunStore(engine)
    ids = [f"bench-{i:05d}" for i in range(runs)]
    try:
        for i, run_id in enumerate(ids):
            store.create(run_id, "pack16", "scenario: pack16\n", seed=i, owner="bench", fasteners=16)
            store.start(run_id, "bench")
            for step in range(EVENTS_PER_RUN):
                store.append_event(run_id, "step", {"index": step, "action": f"(mate s{step + 1})"})
            store.finish(run_id, RunStatus.SUCCEEDED, summary={"removed": 16})
    finally:
        engine.dispose()
    return ids


async def _get_load(
    host: str, port: int, paths: list[str], clients: int, seconds: float
) -> tuple[list[float], int]:
    """GET ``paths`` in turn from ``clients`` keep-alive clients for ``seconds``: latencies, errors."""
    latencies: list[float] = []
    errors = 0
    deadline = time.perf_counter() + seconds

    async def one_client(offset: int) -> None:
        nonlocal errors
        async with LoopbackClient(host, port) as client:
            turn = offset
            while time.perf_counter() < deadline:
                start = time.perf_counter()
                status, _ = await client.get(paths[turn % len(paths)])
                latencies.append(time.perf_counter() - start)
                errors += status != 200
                turn += clients

    await asyncio.gather(*(one_client(i) for i in range(clients)))
    return latencies, errors


def store_rows(base: str, database_url: str, backend: str, seconds: float) -> list[BenchRow]:
    """Seed the store, then time run pages and single runs at :data:`CLIENTS` clients."""
    ids = seed_runs(database_url)
    host, port = base.removeprefix("http://").rsplit(":", 1)
    rows: list[BenchRow] = []
    for label, paths in (("runs page (20)", [PAGE]), ("run by id", [f"/v1/runs/{i}" for i in ids])):
        asyncio.run(_get_load(host, int(port), paths, 2, 0.5))  # warm connections and the pool
        start = time.perf_counter()
        latencies, errors = asyncio.run(_get_load(host, int(port), paths, CLIENTS, seconds))
        elapsed = time.perf_counter() - start
        case = f"{label} · {backend} · {CLIENTS} clients"
        rows += [
            BenchRow("requests", case, len(latencies), "requests", detail=f"{len(ids)} runs stored"),
            BenchRow("errors", case, errors, "requests", 0.0, detail="not 200"),
            BenchRow("requests/s", case, len(latencies) / elapsed, "1/s"),
            BenchRow("p99 latency", case, percentile(latencies, 0.99) * 1000 if latencies else 0.0, "ms"),
        ]
    return rows

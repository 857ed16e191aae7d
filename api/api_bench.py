"""The service benchmark: plan requests per second and latency on loopback vs in-process planning.

A real server process (uvicorn, SQLite store in a temporary folder) answers plan requests for a
4- and a 16-fastener state from 1, 8 and 32 concurrent clients; the same requests are planned
in-process by :class:`~api.plan_service.PlanService`, and the overhead ratio is the service's
median latency at one client over the in-process median.
"""

from __future__ import annotations

import asyncio
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import httpx

from api.plan_service import PlanService
from api.schemas.plans import StatePlanCreate
from planner.planner_bench import percentile

CLIENTS = (1, 8, 32)
SIZES = (4, 16)


@dataclass(frozen=True)
class BenchRow:
    """One state × concurrency measurement."""

    fasteners: int
    clients: int
    requests: int
    errors: int
    requests_per_s: float
    p50_ms: float
    p99_ms: float
    in_process_p50_ms: float
    overhead: float

    def as_dict(self) -> dict[str, object]:
        """Return the row as JSON-ready values."""
        return asdict(self)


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


def free_port() -> int:
    """Return a TCP port free on loopback right now."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


@contextmanager
def server_process(workers: int = 1) -> Iterator[str]:
    """Start ``unfasten serve`` in a subprocess with a throw-away SQLite store; yield its base URL."""
    port = free_port()
    with tempfile.TemporaryDirectory(prefix="unfasten-bench-") as folder:
        env = {**os.environ, "UNFASTEN_DATABASE_URL": f"sqlite:///{Path(folder) / 'bench.db'}"}
        env.pop("UNFASTEN_API_KEY", None)
        command = [
            sys.executable,
            "-c",
            "from api.cli import main; main()",
            "serve",
            "--port",
            str(port),
            "--workers",
            str(workers),
            "--log-level",
            "warning",
        ]
        process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        base = f"http://127.0.0.1:{port}"
        try:
            wait_ready(base, process)
            yield base
        finally:
            process.terminate()
            try:
                process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
            if process.stderr is not None:
                process.stderr.close()


def wait_ready(base: str, process: subprocess.Popen[bytes], timeout: float = 60.0) -> None:
    """Poll ``/healthz`` until the server answers; raise if it died or took too long."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            err = process.stderr.read().decode() if process.stderr else ""
            raise RuntimeError(f"server exited with {process.returncode}: {err[-2000:]}")
        try:
            if httpx.get(f"{base}/healthz", timeout=1.0).status_code == 200:
                return
        except httpx.TransportError:
            pass
        time.sleep(0.1)
    raise RuntimeError(f"server at {base} not ready within {timeout} s")


class LoopbackClient:
    """A minimal HTTP/1.1 keep-alive client on one connection (a load generator, like wrk).

    httpx's own per-request work is about as large as the server's on this machine, so the
    benchmark speaks HTTP with asyncio streams to measure the service rather than the client.
    """

    def __init__(self, host: str, port: int) -> None:
        self.host = host
        self.port = port
        self.reader: asyncio.StreamReader | None = None
        self.writer: asyncio.StreamWriter | None = None

    async def __aenter__(self) -> LoopbackClient:
        self.reader, self.writer = await asyncio.open_connection(self.host, self.port)
        return self

    async def __aexit__(self, *exc: object) -> None:
        if self.writer is not None:
            self.writer.close()
            await self.writer.wait_closed()

    async def post(self, path: str, body: bytes) -> tuple[int, bytes]:
        """Send one POST and return the status and body."""
        assert self.reader is not None and self.writer is not None
        head = (
            f"POST {path} HTTP/1.1\r\nHost: {self.host}\r\nContent-Type: application/json\r\n"
            f"Content-Length: {len(body)}\r\n\r\n"
        )
        self.writer.write(head.encode() + body)
        await self.writer.drain()
        status_line = await self.reader.readline()
        length = 0
        while (line := await self.reader.readline()) not in (b"\r\n", b""):
            name, _, value = line.partition(b":")
            if name.strip().lower() == b"content-length":
                length = int(value)
        return int(status_line.split()[1]), await self.reader.readexactly(length)


async def _load(base: str, body: dict[str, Any], clients: int, seconds: float) -> tuple[list[float], int]:
    latencies: list[float] = []
    errors = 0
    host, port = base.removeprefix("http://").rsplit(":", 1)
    payload = json.dumps(body).encode()
    deadline = time.perf_counter() + seconds

    async def one_client() -> None:
        nonlocal errors
        async with LoopbackClient(host, int(port)) as client:
            while time.perf_counter() < deadline:
                start = time.perf_counter()
                status, answer = await client.post("/v1/plans", payload)
                latencies.append(time.perf_counter() - start)
                if status != 200 or b'"solved":true' not in answer:
                    errors += 1

    await asyncio.gather(*(one_client() for _ in range(clients)))
    return latencies, errors


def run_api_bench(
    clients: Sequence[int] = CLIENTS,
    sizes: Sequence[int] = SIZES,
    seconds: float = 3.0,
    workers: int = 1,
    progress: Callable[[str], None] | None = None,
) -> list[BenchRow]:
    """Measure every size × concurrency against one server process; return the rows."""
    rows = []
    with server_process(workers) as base:
        for size in sizes:
            body = state_request(size)
            baseline = in_process_p50(body)
            asyncio.run(_load(base, body, 2, 0.5))  # warm the server's template cache and connections
            for count in clients:
                if progress is not None:
                    progress(f"{size} fasteners, {count} clients")
                start = time.perf_counter()
                latencies, errors = asyncio.run(_load(base, body, count, seconds))
                elapsed = time.perf_counter() - start
                p50 = statistics.median(latencies)
                rows.append(
                    BenchRow(
                        fasteners=size,
                        clients=count,
                        requests=len(latencies),
                        errors=errors,
                        requests_per_s=len(latencies) / elapsed,
                        p50_ms=p50 * 1000,
                        p99_ms=percentile(latencies, 0.99) * 1000,
                        in_process_p50_ms=baseline * 1000,
                        overhead=p50 / baseline,
                    )
                )
    return rows

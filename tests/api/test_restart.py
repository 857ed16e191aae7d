"""Kill a real server with SIGKILL mid-run, start it again: the run is interrupted with every step so far."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
import pytest

from api.bench.server_process import free_port, wait_ready
from api.storage.database import make_engine
from api.storage.run_store import RunStore

SLOW_SERVER = Path(__file__).with_name("slow_server.py")
CLI = ["-c", "from api.cli import main; main()", "serve", "--log-level", "warning"]


def scenario_text(fasteners: int) -> str:
    rows = "".join(
        # 19 mm apart: a socket over one M8 head clears the next
        f"  - {{id: s{i + 1}, size: M8, cover: top, at: [{-0.28 + 0.019 * i:.3f}, 0.0], "
        "engaged_length_mm: 8.0}\n"
        for i in range(fasteners)
    )
    cover = "  - {id: top, center: [0, 0, 0.1], size: [0.6, 0.2]}"
    return f"name: long-pack\nseed: 2\ncovers:\n{cover}\nfasteners:\n{rows}"


def steps_in_store(database_url: str, run_id: str) -> int:
    engine = make_engine(database_url)
    try:
        return len(RunStore(engine).steps(run_id))
    finally:
        engine.dispose()


@contextmanager
def server(args: list[str], database_url: str) -> Iterator[tuple[subprocess.Popen[bytes], httpx.Client]]:
    port = free_port()
    env = {**os.environ, "UNFASTEN_DATABASE_URL": database_url, "UNFASTEN_HEARTBEAT_SECONDS": "0.5"}
    env.pop("UNFASTEN_API_KEY", None)
    process = subprocess.Popen(
        [sys.executable, *[a.replace("PORT", str(port)) for a in args]],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        wait_ready(base, process)
        with httpx.Client(base_url=base, timeout=30.0) as client:
            yield process, client
    finally:
        if process.poll() is None:
            process.terminate()
            process.wait(timeout=30)
        if process.stderr is not None:
            process.stderr.close()


@pytest.mark.slow
def test_sigkill_mid_run_leaves_an_interrupted_run_with_its_steps(database_url: str) -> None:
    with server([str(SLOW_SERVER), "PORT"], database_url) as (process, client):
        run_id = client.post("/v1/runs", json={"scenario_text": scenario_text(30)}).json()["id"]
        deadline = time.monotonic() + 60
        seen = 0
        while seen < 4 and time.monotonic() < deadline:
            seen = client.get(f"/v1/runs/{run_id}").json()["progress"]["steps"]
            time.sleep(0.05)
        assert seen >= 4
        os.kill(process.pid, signal.SIGKILL)
        process.wait(timeout=10)
        assert process.returncode == -signal.SIGKILL
        time.sleep(1.0)  # a run's child process that outlived the server would commit more steps
        frozen = steps_in_store(database_url, run_id)
    with server([*CLI, "--port", "PORT"], database_url) as (_, client):
        run = client.get(f"/v1/runs/{run_id}").json()
        assert run["status"] == "interrupted" and "stopped after" in run["reason"]
        trace = client.get(f"/v1/runs/{run_id}/trace").json()
        assert trace["status"] == "interrupted"
        assert len(trace["steps"]) == run["progress"]["steps"] == frozen >= seen
        assert [s["index"] for s in trace["steps"]] == list(range(len(trace["steps"])))
        with client.stream("GET", f"/v1/runs/{run_id}/events") as stream:
            lines = [line for line in stream.iter_lines() if line.startswith("event:")]
        assert lines[-1] == "event: run-finished"
        assert client.get("/v1/runs", params={"status": "interrupted"}).json()["total"] == 1

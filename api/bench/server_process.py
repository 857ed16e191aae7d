"""A real ``unfasten serve`` in a subprocess on a free loopback port, for the api bench and restart tests."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx


def free_port() -> int:
    """Return a TCP port free on loopback right now."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


@contextmanager
def server_process(workers: int = 1, database_url: str | None = None) -> Iterator[str]:
    """Start ``unfasten serve`` in a subprocess; yield its base URL.

    The store is ``database_url`` (an empty database the caller made, see
    :mod:`api.bench.bench_database`) or a throw-away SQLite file.
    """
    port = free_port()
    with tempfile.TemporaryDirectory(prefix="unfasten-bench-") as folder:
        url = database_url or f"sqlite:///{Path(folder) / 'bench.db'}"
        env = {**os.environ, "UNFASTEN_DATABASE_URL": url}
        env.pop("UNFASTEN_API_KEY", None)
        env.pop("UNFASTEN_PROTECT_READS", None)
        env["UNFASTEN_PLAN_RATE_LIMIT"] = "0"  # the load comes from one address: measure the service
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

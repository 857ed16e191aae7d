"""Headless Chromium (Debian's /usr/bin/chromium) for viewer tests."""

import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest

from api.bench.server_process import free_port, wait_ready

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
SLOW_SERVER = Path(__file__).resolve().parents[1] / "api" / "slow_server.py"
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-quic",
    "--no-first-run",
    "--disable-component-update",
    "--disable-sync",
]


def _run(args: list[str]) -> str:
    with tempfile.TemporaryDirectory() as profile:
        done = subprocess.run(
            [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args],
            capture_output=True,
            text=True,
            timeout=90,
            check=True,
        )
    return done.stdout


@pytest.fixture
def dump_dom():
    """Return a function: rendered DOM (after scripts ran) of a file or URL."""
    if not Path(CHROMIUM).exists():
        pytest.fail("chromium is not installed: run `make system-deps`")
    return lambda url: _run(["--virtual-time-budget=3000", "--dump-dom", url])


@pytest.fixture
def screenshot(tmp_path):
    """Return a function: path of a PNG screenshot of a file or URL."""

    def shoot(url: str) -> Path:
        out = tmp_path / "shot.png"
        _run(["--window-size=1300,1000", f"--screenshot={out}", url])
        return out

    return shoot


@pytest.fixture()
def served(tmp_path: Path) -> Iterator[str]:
    """A service whose scripted cell sleeps before every action, on a fresh SQLite store."""
    port = free_port()
    env = {**os.environ, "UNFASTEN_DATABASE_URL": f"sqlite:///{tmp_path / 'runs.sqlite'}"}
    env.pop("UNFASTEN_API_KEY", None)
    process = subprocess.Popen(
        [sys.executable, str(SLOW_SERVER), str(port)], env=env, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL, cwd=SLOW_SERVER.parent,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        wait_ready(base, process)
        yield base
    finally:
        process.terminate()
        process.wait(timeout=30)


@pytest.fixture()
def artifacts(request: pytest.FixtureRequest) -> Path:
    """A folder that keeps this test's screenshots after the run (``$UNFASTEN_ARTIFACTS``, else
    ``runs/test-artifacts``), one subfolder per test."""
    default = Path(__file__).resolve().parents[2] / "runs" / "test-artifacts"
    root = Path(os.environ.get("UNFASTEN_ARTIFACTS", default))
    folder = root / request.node.name.replace("/", "_")
    folder.mkdir(parents=True, exist_ok=True)
    return folder

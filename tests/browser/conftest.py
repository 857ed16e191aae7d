"""Headless Chromium (Debian's /usr/bin/chromium) for viewer tests."""

import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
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

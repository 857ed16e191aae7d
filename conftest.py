"""Test-wide settings: the planner's persistent template cache lives in a folder of this session."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator

import pytest


@pytest.fixture(autouse=True, scope="session")
def _session_template_cache() -> Iterator[None]:
    """Keep the user's cache folder out of the tests; subprocesses inherit the variable."""
    before = os.environ.get("UNFASTEN_CACHE_DIR")
    with tempfile.TemporaryDirectory(prefix="unfasten-cache-") as folder:
        os.environ["UNFASTEN_CACHE_DIR"] = folder
        yield
    if before is None:
        os.environ.pop("UNFASTEN_CACHE_DIR", None)
    else:
        os.environ["UNFASTEN_CACHE_DIR"] = before

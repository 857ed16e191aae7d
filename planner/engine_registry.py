"""The unified-planning engines unfasten can call, by name; light to import (no engine is loaded).

:mod:`planner.engines` calls them; the CLI and the service take their choices from here.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class EngineSpec:
    """How to call one unified-planning engine."""

    name: str
    native_timeout: bool
    description: str


ENGINES: dict[str, EngineSpec] = {
    "pyperplan": EngineSpec("pyperplan", False, "pyperplan (Python, in-process, STRIPS + typing)"),
    "fast-downward": EngineSpec("fast-downward", True, "Fast Downward lama-first (subprocess)"),
    "tamer": EngineSpec("tamer", False, "TAMER (C library, in-process)"),
}
DEFAULT_ENGINE = "pyperplan"

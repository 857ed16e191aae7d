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
    # reads PDDL action costs from static numeric fluents itself, ``(increase (total-cost)
    # (travel-cost ?a ?b))`` with ``(= (travel-cost f1 f2) 13)`` in the initial state, which
    # unified-planning's kind check refuses as real-valued and partly undefined (planner/action_costs.py)
    integral_action_costs: bool = False


ENGINES: dict[str, EngineSpec] = {
    "pyperplan": EngineSpec("pyperplan", False, "pyperplan (Python, in-process, STRIPS + typing)"),
    "fast-downward": EngineSpec(
        "fast-downward", True, "Fast Downward lama-first (subprocess)", integral_action_costs=True
    ),
    "tamer": EngineSpec("tamer", False, "TAMER (C library, in-process)"),
}
DEFAULT_ENGINE = "pyperplan"

"""Golden traces: one recorded run per library scenario under ``tests/golden/``, replayed in CI.

A golden trace is the trace of a library scenario on its own seed (telemetry series left out:
no decision reads them) and its run record beside it (docs/replay.md). ``unfasten golden update``
runs the scenarios again and rewrites them, saying for each what changed: a reviewer sees a
behaviour change as a divergence and as a diff of the committed files.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from api.run_program import RunResult, run_scenario
from planner.run_record import RunRecord, record_path
from planner.trace import Trace, TraceStep
from planner.trace_diff import first_divergence
from sim.scenario import library, load_scenario

GOLDEN_DIR = Path("tests") / "golden"


@dataclass(frozen=True)
class GoldenChange:
    """What an update did to one golden trace."""

    scenario: str
    path: Path
    change: str  # "new", "same", or the first divergence from the old trace


def golden_path(scenario: str, seed: int, directory: Path = GOLDEN_DIR) -> Path:
    """Return the path of a scenario's golden trace."""
    return directory / f"{scenario}-seed{seed}.json"


def golden_traces(directory: Path = GOLDEN_DIR) -> list[Path]:
    """Return every golden trace (the JSON files that have a record beside them), sorted."""
    return sorted(p for p in directory.glob("*.json") if record_path(p).exists())


def read_golden(path: Path) -> tuple[Trace, RunRecord]:
    """Return a golden trace and its record."""
    trace = Trace.model_validate_json(path.read_text(encoding="utf-8"))
    return trace, RunRecord.read(record_path(path))


def without_series(trace: Trace) -> Trace:
    """Return the trace without its telemetry values (the names stay; no decision reads them)."""
    steps = [
        TraceStep.model_validate({**s.model_dump(), "telemetry": [
            {**t.model_dump(), "values": []} for t in s.telemetry
        ]})
        for s in trace.steps
    ]
    return trace.model_copy(update={"steps": steps, "wall_seconds": 0.0})


def write_golden(result: RunResult, path: Path) -> None:
    """Write a run's trace (without series) and its record as a golden trace."""
    if result.record is None:
        raise ValueError("a golden trace needs the run's record")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(without_series(result.trace).model_dump_json(indent=1) + "\n", encoding="utf-8")
    result.record.write(record_path(path))


def update_golden(scenarios: list[str] | None = None, directory: Path = GOLDEN_DIR) -> list[GoldenChange]:
    """Run each scenario (default: the library) on its seed, rewrite its golden trace, say what changed."""
    changes = []
    for name in scenarios or list(library()):
        scenario = load_scenario(name)
        path = golden_path(scenario.name, scenario.seed, directory)
        old = read_golden(path) if path.exists() and record_path(path).exists() else None
        result = run_scenario(scenario)
        change = "new"
        if old is not None:
            divergence = first_divergence(old[0], result.trace)
            change = "same" if divergence is None else divergence.render()
        write_golden(result, path)
        changes.append(GoldenChange(scenario.name, path, change))
    return changes


@dataclass(frozen=True)
class Warming:
    """What :func:`warm_templates` did: traces replayed, templates now stored per engine, seconds."""

    traces: int
    templates: dict[str, int]
    added: dict[str, int]
    diverged: tuple[str, ...]  # golden traces whose decisions differ now (they still warmed the store)
    seconds: float


def warm_templates(directory: Path = GOLDEN_DIR) -> Warming:
    """Solve the library's one-fastener templates into the persistent store: replay every golden trace.

    The golden traces hold the grounded states the library's scenarios reach, so their decision
    replays solve exactly the signatures a first ``unfasten run`` of the library would solve
    cold; the store (``planner/template_store.py``) keeps them for every later process.
    """
    from api.replay import DecisionReplayer
    from api.run_header import loop_config

    start = time.perf_counter()
    replayer = DecisionReplayer()
    before: dict[str, int] = {}
    diverged = []
    paths = golden_traces(directory)
    for path in paths:
        trace, record = read_golden(path)
        engine = loop_config(record.header).engine
        if engine not in before:
            before[engine] = len(replayer.templates_of(engine))
        if not replayer.replay(trace, record).same:
            diverged.append(path.name)
    after = {engine: len(store) for engine, store in replayer.templates.items()}
    added = {engine: count - before.get(engine, 0) for engine, count in after.items()}
    return Warming(len(paths), after, added, tuple(diverged), time.perf_counter() - start)

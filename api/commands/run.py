"""``unfasten run SCENARIO``: the planner loop driving the robot skills on the PyBullet simulator."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TaskID, TextColumn, TimeElapsedColumn

from api.telemetry_files import TelemetryFiles, telemetry_dir
from api.trace_summary import print_summary, write_trace
from domain.errors import UnfastenError
from domain.outcome import Telemetry
from planner.replan_loop import LoopConfig, ReplanLoop, RunObserver
from planner.trace import RunStatus, Trace, TraceStep
from predicates.grounding import SENSED_BY, ground
from primitives.robot_executor import RobotExecutor
from sim.scenario import load_scenario
from sim.truth import WorldTruth
from sim.world import build_backend

console = Console(width=150)
SUMMARY_FIELDS = ("id", "kind", "size", "outcome", "steps", "sim_seconds", "reason")


class _Progress:
    """Advance a rich progress bar by finished fasteners; show the step being run."""

    def __init__(self, progress: Progress, task: TaskID) -> None:
        self.progress = progress
        self.task = task

    def on_step(self, trace: Trace, step: TraceStep, telemetry: Telemetry) -> None:
        what = step.action or "done"
        self.progress.update(self.task, description=f"step {step.index:>3} {what[:48]:<48} {step.outcome}")

    def on_event(self, kind: str, payload: Mapping[str, object]) -> None:
        if kind == "fastener-outcome":
            self.progress.advance(self.task)


def summary(trace: Trace) -> dict[str, object]:
    """Return the ``--json`` summary of a run."""
    return {
        "fasteners": [
            {
                name: getattr(f, name).value if name == "outcome" else getattr(f, name)
                for name in SUMMARY_FIELDS
            }
            for f in trace.fasteners
        ],
        "removed": trace.removed,
        "handed_over": trace.handed_over,
        "replans": trace.replans,
        "sim_seconds": trace.sim_seconds,
        "wall_seconds": trace.wall_seconds,
    }


def default_trace_path(scenario_name: str, seed: int | None) -> Path:
    """Return ``traces/<scenario>-seed<N>.json`` (the scenario's own seed when none is given)."""
    scenario = load_scenario(scenario_name)
    return Path("traces") / f"{scenario.name}-seed{scenario.seed if seed is None else seed}.json"


def run_scenario(scenario_name: str, seed: int | None = None, observer: RunObserver | None = None) -> Trace:
    """Build the scenario's world, run the replan loop over the robot executor, return the trace."""
    return run_with_truth(scenario_name, seed, observer)[0]


def run_with_truth(
    scenario_name: str, seed: int | None = None, observer: RunObserver | None = None
) -> tuple[Trace, WorldTruth]:
    """Run like :func:`run_scenario` and also return the world's ground truth at the end (benchmarks)."""
    scenario = load_scenario(scenario_name)
    seed = scenario.seed if seed is None else seed
    backend = build_backend(scenario, seed)
    try:
        config = LoopConfig(scenario=scenario.name, seed=seed)
        trace = ReplanLoop(RobotExecutor(backend), ground, SENSED_BY, config, observer=observer).run()
        return trace, backend.truth()
    finally:
        backend.close()


def run(
    scenario: Annotated[str, typer.Argument(help="library scenario name (e.g. pack16) or a YAML file")],
    seed: Annotated[int | None, typer.Option(help="seed (default: the scenario's)")] = None,
    trace_file: Annotated[
        Path | None, typer.Option("--trace", help="trace JSON path (default traces/SCENARIO-seedN.json)")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print the run summary as JSON")] = False,
) -> None:
    """Unfasten a simulated pack: plan, dispatch each action to its robot skill, re-ground, replan."""
    try:
        total = len(load_scenario(scenario).fasteners)
    except UnfastenError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=Console(stderr=True), transient=True, disable=as_json) as progress:
        task = progress.add_task("building the world", total=total)
        path = trace_file or default_trace_path(scenario, seed)
        trace = run_scenario(scenario, seed, TelemetryFiles(telemetry_dir(path), _Progress(progress, task)))
    write_trace(trace, path)
    if as_json:
        typer.echo(json.dumps(summary(trace)))
    else:
        print_summary(trace, console, str(path))
        console.print(f"viewer: {path.with_suffix('.html').resolve().as_uri()}", highlight=False)
    pending = len(trace.fasteners) - trace.removed - trace.handed_over
    if pending or trace.status is not RunStatus.COMPLETED:
        raise typer.Exit(1)  # a hand-over is an honest outcome; an unfinished run is a failure


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``run`` to the app."""
    del bench
    app.command("run")(run)

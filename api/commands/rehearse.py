"""``unfasten rehearse``: run the planner loop on a pack of the scripted test-double cell."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TaskID, TextColumn

from api.trace_summary import print_summary, write_trace
from domain.outcome import Telemetry
from planner.engines import DEFAULT_ENGINE, ENGINES
from planner.replan_loop import LoopConfig, ReplanLoop
from planner.trace import Trace, TraceStep
from predicates.grounding import SENSED_BY, ground
from sim.doubles.scripted_cell import ScriptedCell

console = Console(width=150)


class _ProgressObserver:
    """Advance a progress bar by finished fasteners."""

    def __init__(self, progress: Progress, task: TaskID) -> None:
        self.progress = progress
        self.task = task

    def on_step(self, trace: Trace, step: TraceStep, telemetry: Telemetry) -> None:
        self.progress.update(self.task, description=f"step {step.index} {step.action or 'done'}")

    def on_event(self, kind: str, payload: object) -> None:
        if kind == "fastener-outcome":
            self.progress.advance(self.task)


def rehearse(
    fasteners: Annotated[int, typer.Option(min=1, max=512, help="fasteners in the pack")] = 16,
    seed: Annotated[int, typer.Option(help="seed of the pack and its troubles")] = 0,
    engine: Annotated[str, typer.Option(help=f"one of {', '.join(ENGINES)}")] = DEFAULT_ENGINE,
    trace_file: Annotated[Path | None, typer.Option("--trace", help="write the trace JSON here")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print the trace summary as JSON")] = False,
) -> None:
    """Plan and execute a pack against the scripted test-double cell (no physics) and summarise."""
    if engine not in ENGINES:
        typer.echo(f"error: unknown engine {engine!r} (known: {', '.join(ENGINES)})", err=True)
        raise typer.Exit(2)
    cell = ScriptedCell.random_pack(fasteners, seed)
    config = LoopConfig(engine=engine, scenario=f"scripted-{fasteners}", seed=seed)
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn())
    with Progress(*columns, console=Console(stderr=True), transient=True, disable=as_json) as progress:
        task = progress.add_task("planning", total=fasteners)
        trace = ReplanLoop(cell, ground, SENSED_BY, config, observer=_ProgressObserver(progress, task)).run()
    if trace_file is not None:
        write_trace(trace, trace_file)
    if as_json:
        typer.echo(
            trace.model_dump_json(
                include={
                    "status",
                    "fasteners",
                    "removed",
                    "handed_over",
                    "replans",
                    "sim_seconds",
                    "wall_seconds",
                }
            )
        )
    else:
        print_summary(trace, console, str(trace_file or ""))
        if trace_file is not None:
            console.print(f"viewer: {trace_file.with_suffix('.html').resolve().as_uri()}", highlight=False)


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``rehearse`` to the app."""
    app.command("rehearse")(rehearse)

"""``unfasten rehearse``: run the planner loop on a pack of the scripted test-double cell."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from planner.engine_registry import DEFAULT_ENGINE, ENGINES

if TYPE_CHECKING:
    from rich.progress import Progress, TaskID

    from domain.outcome import Telemetry
    from planner.trace import Trace, TraceStep

ENGINE_HELP = "planning engine: " + ", ".join(ENGINES) + f" (default {DEFAULT_ENGINE})"


class _ProgressObserver:
    """Advance a progress bar by finished fasteners."""

    def __init__(self, progress: Progress, task: TaskID) -> None:
        self.progress = progress
        self.task = task

    def on_step(self, trace: Trace, step: TraceStep, telemetry: Telemetry) -> None:
        self.progress.update(self.task, description=f"step {step.index} {step.action or 'done'}")

    def on_event(self, kind: str, payload: Mapping[str, object]) -> None:
        if kind == "fastener-outcome":
            self.progress.advance(self.task)


def rehearse(
    fasteners: Annotated[int, typer.Option(min=1, max=512, help="fasteners in the pack")] = 16,
    seed: Annotated[int, typer.Option(help="seed of the pack and its troubles")] = 0,
    engine: Annotated[str, typer.Option(help=ENGINE_HELP)] = DEFAULT_ENGINE,
    trace_file: Annotated[Path | None, typer.Option("--trace", help="write the trace JSON here")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print the trace summary as JSON")] = False,
) -> None:
    """Plan and execute a pack against the scripted test-double cell (no physics) and summarise."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

    from api.commands.run import summary
    from api.run_program import replan_loop
    from api.trace_summary import print_summary, write_trace
    from domain.errors import UnknownNameError, lookup
    from planner.replan_loop import LoopConfig
    from sim.doubles.scripted_cell import ScriptedCell

    try:
        lookup(ENGINES, engine, "engine")
    except UnknownNameError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    cell = ScriptedCell.random_pack(fasteners, seed)
    config = LoopConfig(engine=engine, scenario=f"scripted-{fasteners}", seed=seed)
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn())
    with Progress(*columns, console=Console(stderr=True), transient=True, disable=as_json) as progress:
        task = progress.add_task("planning", total=fasteners)
        trace = replan_loop(cell, config, _ProgressObserver(progress, task)).run()
    if trace_file is not None:
        write_trace(trace, trace_file)
    if as_json:
        typer.echo(json.dumps(summary(trace)))
    else:
        console = Console(width=150)
        print_summary(trace, console, str(trace_file or ""))
        if trace_file is not None:
            console.print(f"viewer: {trace_file.with_suffix('.html').resolve().as_uri()}", highlight=False)


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``rehearse`` to the app."""
    del bench
    app.command("rehearse")(rehearse)

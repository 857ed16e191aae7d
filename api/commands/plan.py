"""``unfasten plan``: a validated plan of a PDDL problem, solved in a worker process.

The solve runs in a fresh worker (``api/solve_pool.py``): its own working directory for the
engine's files, a fixed hash seed (the same plan on every run), a hard deadline of the time
limit plus a margin and a memory cap. ``-o`` writes the plan in the IPC plan-file format.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from domain.errors import PddlError, UnfastenError, UnknownNameError, UnsupportedPddlError
from planner.engine_registry import DEFAULT_ENGINE, ENGINES

DEADLINE_MARGIN = 5.0  # seconds past the time limit before the worker is killed
console = Console(width=150)
err_console = Console(stderr=True)


def plan(
    domain: Annotated[Path, typer.Argument(help="PDDL domain file", exists=True, dir_okay=False)],
    problem: Annotated[Path, typer.Argument(help="PDDL problem file", exists=True, dir_okay=False)],
    engine: Annotated[str, typer.Option(help=f"one of {', '.join(ENGINES)}")] = DEFAULT_ENGINE,
    time_limit: Annotated[float, typer.Option(help="seconds for the engine")] = 60.0,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
    output: Annotated[
        Path | None,
        typer.Option("--output", "-o", help="write the plan here (IPC plan format)", dir_okay=False),
    ] = None,
    memory_mb: Annotated[int, typer.Option(help="memory cap of the solve, MiB", min=64)] = 2048,
) -> None:
    """Print a validated plan for a PDDL domain and problem."""
    from api.plan_jobs import plan_files_job  # unified-planning loads here, not at CLI start-up
    from api.solve_pool import run_isolated
    from planner.ipc_plan import ipc_plan_text

    try:
        if engine not in ENGINES:
            raise UnknownNameError("engine", engine, ENGINES)
        job = (plan_files_job, domain.resolve(), problem.resolve(), engine, time_limit)
        result = run_isolated(time_limit + DEADLINE_MARGIN, memory_mb, *job)
    except (PddlError, UnsupportedPddlError, UnknownNameError) as exc:
        err_console.print(f"[red]error:[/red] {exc}", highlight=False)
        raise typer.Exit(2) from None
    except UnfastenError as exc:
        err_console.print(f"[red]error:[/red] {exc}", highlight=False)
        raise typer.Exit(1) from None
    steps = [str(a) for a in result.plan]
    if output is not None and result.solved:
        output.write_text(ipc_plan_text(result.plan, result.cost), encoding="utf-8")
    if as_json:
        payload = {
            "status": result.status.name.lower(),
            "plan": steps,
            "engine": engine,
            "seconds": round(result.seconds, 4),
        }
        if result.solved:
            payload["cost"] = result.plan_cost
        if result.reason:
            payload["reason"] = result.reason
        typer.echo(json.dumps(payload))
    else:
        console.print(
            f"{result.status.name.lower()} by {engine} in {result.seconds:.3f} s"
            + (f": {result.reason}" if result.reason else ""),
            highlight=False,
        )
        if result.solved:
            typer.echo(ipc_plan_text(result.plan, result.cost), nl=False)
    if not result.solved:
        raise typer.Exit(1)


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``plan`` to the app."""
    del bench
    app.command("plan")(plan)

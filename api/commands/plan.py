"""``unfasten plan``: a validated plan of a PDDL problem."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from domain.errors import PddlError, UnfastenError, UnknownNameError, UnsupportedPddlError
from planner.engine_registry import DEFAULT_ENGINE, ENGINES

console = Console(width=150)
err_console = Console(stderr=True)


def plan(
    domain: Annotated[Path, typer.Argument(help="PDDL domain file", exists=True, dir_okay=False)],
    problem: Annotated[Path, typer.Argument(help="PDDL problem file", exists=True, dir_okay=False)],
    engine: Annotated[str, typer.Option(help=f"one of {', '.join(ENGINES)}")] = DEFAULT_ENGINE,
    time_limit: Annotated[float, typer.Option(help="seconds for the engine")] = 60.0,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Print a validated plan for a PDDL domain and problem."""
    from planner.engines import solve  # unified-planning loads here, not at CLI start-up
    from planner.pddl_text import read_pddl_files

    try:
        if engine not in ENGINES:
            raise UnknownNameError("engine", engine, ENGINES)
        parsed = read_pddl_files(domain, problem)
        result = solve(parsed, engine, time_limit)
    except (PddlError, UnsupportedPddlError, UnknownNameError) as exc:
        err_console.print(f"[red]error:[/red] {exc}", highlight=False)
        raise typer.Exit(2) from None
    except UnfastenError as exc:
        err_console.print(f"[red]error:[/red] {exc}", highlight=False)
        raise typer.Exit(1) from None
    steps = [str(a) for a in result.plan]
    if as_json:
        payload = {
            "status": result.status.name.lower(),
            "plan": steps,
            "engine": engine,
            "seconds": round(result.seconds, 4),
        }
        if result.reason:
            payload["reason"] = result.reason
        typer.echo(json.dumps(payload))
    else:
        console.print(
            f"{result.status.name.lower()} by {engine} in {result.seconds:.3f} s"
            + (f": {result.reason}" if result.reason else ""),
            highlight=False,
        )
        for i, step in enumerate(steps):
            console.print(f"{i:3d}  {step}", highlight=False)
    if not result.solved:
        raise typer.Exit(1)


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``plan`` to the app."""
    del bench
    app.command("plan")(plan)

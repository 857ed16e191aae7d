"""``unfasten plan`` (validated plan of a PDDL problem) and ``unfasten bench planner``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from domain.errors import PddlError, UnfastenError, UnknownNameError, UnsupportedPddlError
from planner.engines import DEFAULT_ENGINE, ENGINES, solve
from planner.pddl_text import read_pddl_files
from planner.planner_bench import run_benchmark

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


def bench_planner(
    as_json: Annotated[bool, typer.Option("--json", help="print JSON rows")] = False,
    sizes: Annotated[str, typer.Option(help="comma-separated pack sizes")] = "1,16,64",
    seed: Annotated[int, typer.Option(help="pack seed")] = 7,
) -> None:
    """Per-replan latency (median, p95) of each engine for packs of 1, 16 and 64 fasteners."""
    pack_sizes = [int(s) for s in sizes.split(",") if s.strip()]
    with Progress(console=err_console, transient=True, disable=as_json) as progress:
        task = progress.add_task("planner bench", total=len(pack_sizes) * (len(ENGINES) + 1))

        def advance(label: str) -> None:
            progress.update(task, advance=1, description=label)

        rows = run_benchmark(pack_sizes, seed=seed, progress=advance)
    if as_json:
        typer.echo(json.dumps([r.as_dict() for r in rows]))
        return
    table = Table(title="unfasten bench planner (per-replan latency over a scripted rollout)")
    for col in (
        "fasteners",
        "engine",
        "median ms",
        "p95 ms",
        "cold ms",
        "plans timed",
        "plan length",
        "baseline length",
        "valid",
        "speed-up vs baseline",
    ):
        table.add_column(col, justify="right")
    for r in rows:
        table.add_row(
            str(r.fasteners),
            r.engine,
            f"{r.median_ms:.2f}",
            f"{r.p95_ms:.2f}",
            f"{r.cold_ms:.1f}",
            str(r.replans),
            str(r.plan_length),
            str(r.baseline_length),
            "yes" if r.valid else "NO",
            f"{r.speedup_vs_baseline:.1f}×",
        )
    console.print(table)


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``plan`` to the app and ``planner`` to the bench group."""
    app.command("plan")(plan)
    bench.command("planner")(bench_planner)

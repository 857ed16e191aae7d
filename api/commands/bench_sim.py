"""``unfasten bench sim``: physics steps/s and real-time factor, camera frame time, scene build time."""

from __future__ import annotations

import json
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from sim.speed_benchmark import BenchRow, run_sim_bench

console = Console(width=150)
err_console = Console(stderr=True)

TARGET = (
    "targets: RTF ≥ 5 unfastening an M10 on one core; 320×240 RGB-D frame ≤ 50 ms; 16-fastener scene ≤ 1 s"
)


def _verdict(row: BenchRow) -> str:
    if row.ok is None:
        return ""
    return "[green]ok[/green]" if row.ok else "[red]miss[/red]"


def bench_sim(as_json: Annotated[bool, typer.Option("--json", help="print JSON rows")] = False) -> None:
    """Steps/s and real-time factor during unfastening, RGB-D frame time, build time of each scenario."""

    def progress(label: str) -> None:
        if not as_json:
            err_console.print(f"[dim]… {label}[/dim]", highlight=False)

    rows = run_sim_bench(progress)
    if as_json:
        typer.echo(json.dumps([r.as_dict() for r in rows]))
        return
    table = Table(title="unfasten bench sim (PyBullet DIRECT, 1 ms steps, 100 solver iterations)")
    for column, justify in (
        ("metric", "left"),
        ("scenario", "left"),
        ("value", "right"),
        ("unit", "left"),
        ("target", "right"),
        ("", "left"),
        ("detail", "left"),
    ):
        table.add_column(column, justify=justify)  # type: ignore[arg-type]
    for r in rows:
        bound = "" if r.target is None else f"{'≥' if r.at_least else '≤'} {r.target:g}"
        value = f"{r.value:.3f}" if r.unit == "s" else f"{r.value:.1f}"
        table.add_row(r.metric, r.scenario, value, r.unit, bound, _verdict(r), r.detail)
    console.print(table)
    console.print(TARGET, highlight=False)


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``sim`` to the bench group."""
    bench.command("sim")(bench_sim)

"""``unfasten bench api``: plan requests per second and latency of the service vs in-process."""

from __future__ import annotations

import json
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from api.api_bench import run_api_bench

console = Console(width=150)
err_console = Console(stderr=True)

TARGET = (
    "targets: ≥ 200 req/s and p99 ≤ 100 ms at 8 clients (4 fasteners); service overhead ≤ 2× in-process"
    " at the median (the 1-client rows; with more clients the ratio includes queueing behind the others)"
)


def bench_api(
    as_json: Annotated[bool, typer.Option("--json", help="print JSON rows")] = False,
    seconds: Annotated[float, typer.Option(help="load duration per row", min=0.5)] = 3.0,
    clients: Annotated[str, typer.Option(help="comma-separated concurrent clients")] = "1,8,32",
    sizes: Annotated[str, typer.Option(help="comma-separated fastener counts")] = "4,16",
    workers: Annotated[int, typer.Option(help="server worker processes", min=1)] = 1,
) -> None:
    """Plan requests/s and p50/p99 latency at 1, 8 and 32 clients on loopback, beside in-process planning."""
    counts = [int(c) for c in clients.split(",") if c.strip()]
    packs = [int(s) for s in sizes.split(",") if s.strip()]

    def progress(label: str) -> None:
        if not as_json:
            err_console.print(f"[dim]… {label}[/dim]", highlight=False)

    rows = run_api_bench(counts, packs, seconds, workers, progress)
    if as_json:
        typer.echo(json.dumps([r.as_dict() for r in rows]))
        return
    table = Table(title=f"unfasten bench api (loopback, {workers} server process, {seconds:g} s per row)")
    for column in (
        "fasteners",
        "clients",
        "requests",
        "errors",
        "req/s",
        "p50 ms",
        "p99 ms",
        "in-process p50 ms",
        "p50 / in-process",
    ):
        table.add_column(column, justify="right")
    for r in rows:
        table.add_row(
            str(r.fasteners),
            str(r.clients),
            str(r.requests),
            str(r.errors),
            f"{r.requests_per_s:.0f}",
            f"{r.p50_ms:.2f}",
            f"{r.p99_ms:.2f}",
            f"{r.in_process_p50_ms:.2f}",
            f"{r.overhead:.1f}×",
        )
    console.print(table)
    console.print(TARGET, highlight=False)


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``api`` to the bench group."""
    bench.command("api")(bench_api)

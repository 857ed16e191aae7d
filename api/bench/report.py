"""Print a bench's rows as a rich table with a title and a targets line, or as one JSON object.

JSON shape, the same for every bench::

    {"bench": "sim", "status": "ok" | "miss", "seed": 0 | null, "trials": 120 | null,
     "rows": [{"metric", "case", "value", "unit", "target", "at_least", "detail", "status"}, ...]}

The top-level ``status`` is ``miss`` when any row with a target misses it.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass

from rich.console import Console
from rich.table import Table

from api.bench.bench_row import BenchRow, Status

Progress = Callable[[str], None]
DIGITS = {"s": 3, "ms": 2, "mm": 3, "rad": 4, "×": 2}  # decimals per unit; everything else gets one
VERDICT = {"ok": "[green]ok[/green]", "miss": "[red]miss[/red]", "info": ""}
COLUMNS = (
    ("metric", "left"),
    ("case", "left"),
    ("value", "right"),
    ("unit", "left"),
    ("target", "right"),
    ("", "left"),
    ("detail", "left"),
)


@dataclass(frozen=True)
class BenchReport:
    """The rows of one bench run with what the table and the JSON say about them."""

    bench: str
    title: str
    rows: tuple[BenchRow, ...]
    targets: str = ""
    seed: int | None = None
    trials: int | None = None

    @property
    def status(self) -> Status:
        """Return ``miss`` if any row misses its target, else ``ok``."""
        return "miss" if any(r.status == "miss" for r in self.rows) else "ok"

    def as_dict(self) -> dict[str, object]:
        """Return the report as JSON-ready values."""
        return {
            "bench": self.bench,
            "status": self.status,
            "seed": self.seed,
            "trials": self.trials,
            "rows": [r.as_dict() for r in self.rows],
        }


def format_value(value: float, unit: str) -> str:
    """Return ``value`` with the decimals its unit deserves (whole numbers without any)."""
    if float(value).is_integer():
        return f"{value:.0f}"
    return f"{value:.{DIGITS.get(unit, 1)}f}"


def format_target(row: BenchRow) -> str:
    """Return the bound as ``≥ 5`` or ``≤ 50`` (empty without a target)."""
    if row.target is None:
        return ""
    return f"{'≥' if row.at_least else '≤'} {row.target:g}"


def table(report: BenchReport) -> Table:
    """Return the rows as a rich table titled with the report's title."""
    out = Table(title=report.title)
    for column, justify in COLUMNS:
        out.add_column(column, justify=justify)  # type: ignore[arg-type]
    for r in report.rows:
        out.add_row(
            r.metric, r.case, format_value(r.value, r.unit), r.unit, format_target(r), VERDICT[r.status],
            r.detail,
        )
    return out


def print_report(report: BenchReport, as_json: bool = False, console: Console | None = None) -> None:
    """Print ``report`` as a table and its targets line, or as one line of JSON."""
    if as_json:
        print(json.dumps(report.as_dict()))
        return
    console = console or Console(width=150)
    console.print(table(report))
    if report.targets:
        console.print(report.targets, highlight=False)


def progress_printer(enabled: bool = True) -> Progress:
    """Return a callback that prints ``… label`` to stderr (a no-op when not ``enabled``)."""
    err = Console(stderr=True)

    def say(label: str) -> None:
        if enabled:
            err.print(f"[dim]… {label}[/dim]", highlight=False)

    return say

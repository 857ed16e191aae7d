"""Print a run trace as a person reads it: per-fastener outcomes and the totals."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console
from rich.table import Table

from api.trace_page import copy_plotly_beside, render_trace_page
from planner.trace import FastenerOutcome, Trace

STYLE = {
    FastenerOutcome.REMOVED: "green",
    FastenerOutcome.HANDED_OVER: "yellow",
    FastenerOutcome.PENDING: "red",
}


def print_summary(trace: Trace, console: Console, trace_path: str = "") -> None:
    """Print the fastener table and a one-line summary of the run."""
    table = Table(title=f"run {trace.scenario or '(unnamed)'} · seed {trace.seed} · {trace.status.value}")
    for col in ("fastener", "kind", "size", "outcome", "steps", "sim s", "reason"):
        table.add_column(col)
    for f in trace.fasteners:
        table.add_row(
            f.id,
            f.kind,
            f.size,
            f"[{STYLE[f.outcome]}]{f.outcome.value}[/]",
            str(f.steps),
            f"{f.sim_seconds:.1f}",
            f.reason,
        )
    console.print(table)
    pending = len(trace.fasteners) - trace.removed - trace.handed_over
    line = (
        f"{trace.removed} removed, {trace.handed_over} handed over, {pending} pending"
        f" · {len(trace.steps)} steps, {trace.replans} replans, {trace.misjudgments} perception misjudgments,"
        f" {trace.disagreements} disagreements"
        f" · sim {trace.sim_seconds:.1f} s, wall {trace.wall_seconds:.1f} s"
    )
    console.print(line + (f" · {trace.message}" if trace.message else ""), highlight=False)
    if trace_path:
        console.print(f"trace written to {trace_path}", highlight=False)


def write_trace(trace: Trace, path: Path) -> Path:
    """Write the trace JSON to ``path`` and its viewer page beside it (same name, ``.html``)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(trace.model_dump_json(indent=1), encoding="utf-8")
    page = path.with_suffix(".html")
    images = f"{path.stem}_telemetry/{{step}}/{{name}}.png"
    page.write_text(render_trace_page(trace, images), encoding="utf-8")
    copy_plotly_beside(page)
    return page

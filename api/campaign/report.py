"""The campaign report: the headline table on the terminal, ``REPORT.md`` and ``index.html`` in a folder.

The false-removal count leads both: a fastener reported removed that is not in the bin is the one
error that must stay at 0 (docs/campaigns.md).
"""

from __future__ import annotations

import json
from pathlib import Path

from rich.console import Console
from rich.table import Table

from api.campaign.comparison import Comparison
from api.campaign.failure_causes import REPORTED_CLASSES
from api.campaign.summary import PHASES, CampaignSummary, Headline

MARKDOWN = "REPORT.md"
PAGE = "index.html"
SUMMARY_JSON = "summary.json"


def headline_table(headline: Headline, title: str = "campaign") -> Table:
    """Return the headline as a rich table; the false-removal row is red unless it is 0."""
    table = Table(title=title)
    table.add_column("")
    table.add_column("", justify="right")
    for label, value in headline.rows():
        if label.startswith("FALSE"):
            style = "bold green" if headline.false_removals == 0 else "bold white on red"
            table.add_row(f"[{style}]{label}[/]", f"[{style}]{value}[/]")
        else:
            table.add_row(label, value)
    return table


def print_headline(headline: Headline, console: Console, title: str = "campaign") -> None:
    """Print the headline table and the false-removal verdict on its own line."""
    console.print(headline_table(headline, title))
    verdict = "ok" if headline.false_removals == 0 else "MUST BE 0"
    style = "bold green" if headline.false_removals == 0 else "bold red"
    console.print(f"[{style}]false removals: {headline.false_removals} ({verdict})[/]", highlight=False)


def print_comparison(comparison: Comparison, console: Console) -> None:
    """Print the before/after table and its notes (same runs, models changed, unpaired runs)."""
    table = Table(title=f"before ({comparison.before_name}) and after ({comparison.after_name})")
    for header, justify in (("", "left"), ("before", "right"), ("after", "right"), ("change", "right")):
        table.add_column(header, justify=justify)  # type: ignore[arg-type]
    for row in comparison.rows():
        table.add_row(*row)
    console.print(table)
    for note in comparison.notes():
        console.print(note, highlight=False)


def comparison_markdown(comparison: Comparison) -> str:
    """Return the before/after section of ``REPORT.md``."""
    lines = [
        f"## Before ({comparison.before_name}) and after ({comparison.after_name})",
        "",
        "| | before | after | change |",
        "| --- | ---: | ---: | ---: |",
        *(f"| {label} | {b} | {a} | {change} |" for label, b, a, change in comparison.rows()),
        "",
        *(f"- {note}" for note in comparison.notes()),
        "",
    ]
    return "\n".join(lines)


def write_report(
    summary: CampaignSummary,
    directory: Path,
    title: str = "campaign",
    comparison: Comparison | None = None,
) -> list[Path]:
    """Write ``REPORT.md``, ``index.html`` (plotly, bundle inline) and ``summary.json``; return them.

    With ``comparison``, the report's Markdown ends with the before/after table and the JSON holds it.
    """
    from api.campaign.report_page import render_page  # plotly loads only when a report is written

    directory.mkdir(parents=True, exist_ok=True)
    numbers: dict[str, object] = dict(summary.headline.as_dict())
    if comparison is not None:
        numbers["comparison"] = comparison.as_dict()
    written = {
        MARKDOWN: markdown(summary, title) + (comparison_markdown(comparison) if comparison else ""),
        PAGE: render_page(summary, title),
        SUMMARY_JSON: json.dumps(numbers, indent=2) + "\n",
    }
    paths = []
    for name, text in written.items():
        path = directory / name
        path.write_text(text, encoding="utf-8")
        paths.append(path)
    return paths


def markdown(summary: CampaignSummary, title: str = "campaign") -> str:
    """Return the report as Markdown."""
    h = summary.headline
    lines = [
        f"# {title}",
        "",
        f"**False removals: {h.false_removals}** (reported removed while the simulator says the "
        "fastener is not in the bin; must be 0)",
        "",
        "| | |",
        "| --- | ---: |",
        *(f"| {label} | {value} |" for label, value in h.rows()),
        "",
    ]
    for b in summary.breakdowns:
        lines += [
            f"## Outcomes per {b.by}",
            "",
            f"| {b.by} | fasteners | removed | handed over | pending | removed % |",
            "| --- | ---: | ---: | ---: | ---: | ---: |",
        ]
        lines += [f"| {v} | {n} | {r} | {ho} | {p} | {100.0 * r / n:.1f} |" for v, n, r, ho, p in b.rows]
        lines.append("")
    lines += _failure_tables(summary)
    lines += _confusion_table(summary)
    lines += _spreads(summary)
    return "\n".join(lines) + "\n"


def _failure_tables(summary: CampaignSummary) -> list[str]:
    lines = [
        "## Failure causes",
        "",
        "Hand-overs per phase and their causes, laid out as Table 2 of the tactile paper "
        '("Nut Unfastening by Robotic Surface Exploration").',
        "",
        "| size | " + " | ".join(f"{p} failures" for p in PHASES) + " | causes |",
        "| --- | " + " | ".join("---:" for _ in PHASES) + " | --- |",
    ]
    for size, per_phase, causes in summary.failures_by_size:
        counts = " | ".join(str(per_phase[p]) for p in PHASES)
        lines.append(f"| {size} | {counts} | {'; '.join(causes) or 'N/A'} |")
    lines += ["", "| phase | cause | hand-overs |", "| --- | --- | ---: |"]
    lines += [f"| {phase} | {cause} | {n} |" for phase, cause, n in summary.causes] or ["| – | none | 0 |"]
    return [*lines, ""]


def _confusion_table(summary: CampaignSummary) -> list[str]:
    faults = sorted({t for t, _ in summary.confusion})
    reported = [c for c in REPORTED_CLASSES if any(r == c for _, r in summary.confusion)]
    lines = [
        "## Hand-over correctness",
        "",
        "True fault (rows) against what the loop reported (columns).",
        "",
        "| true fault | " + " | ".join(reported) + " |",
        "| --- | " + " | ".join("---:" for _ in reported) + " |",
    ]
    for fault in faults:
        lines.append(
            f"| {fault} | " + " | ".join(str(summary.confusion.get((fault, r), 0)) for r in reported) + " |"
        )
    return [*lines, ""]


def _spreads(summary: CampaignSummary) -> list[str]:
    facts = summary.facts
    lines = [
        "## Cost per fastener",
        "",
        "| | mean | p50 | p95 | max |",
        "| --- | ---: | ---: | ---: | ---: |",
    ]
    for label, values in (
        ("cycle time (sim s)", [f.cycle_seconds for f in facts]),
        ("steps", [float(f.steps) for f in facts]),
        ("replans", [float(f.replans) for f in facts]),
        ("re-inserts", [float(f.reinserts) for f in facts]),
    ):
        lines.append(f"| {label} | " + " | ".join(f"{v:.2f}" for v in _stats(values)) + " |")
    return [*lines, ""]


def _stats(values: list[float]) -> tuple[float, float, float, float]:
    if not values:
        return (0.0, 0.0, 0.0, 0.0)
    ordered = sorted(values)

    def at(q: float) -> float:
        return ordered[min(len(ordered) - 1, int(q * (len(ordered) - 1) + 0.5))]

    return (sum(ordered) / len(ordered), at(0.5), at(0.95), ordered[-1])

"""``unfasten run`` (the planner loop on the PyBullet simulator) and ``unfasten scenarios`` (the library).

Heavy modules (the simulator, the planner) are imported inside the commands so that
``unfasten --help`` starts at once.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

if TYPE_CHECKING:
    from rich.progress import Progress, TaskID

    from api.campaign.fastener_facts import FastenerFact
    from domain.outcome import Telemetry
    from planner.trace import Trace, TraceStep

SUMMARY_FIELDS = ("id", "kind", "size", "outcome", "steps", "sim_seconds", "reason")


class _Progress:
    """Advance a rich progress bar by finished fasteners; show the step being run."""

    def __init__(self, progress: Progress, task: TaskID) -> None:
        self.progress = progress
        self.task = task

    def on_step(self, trace: Trace, step: TraceStep, telemetry: Telemetry) -> None:
        what = step.action or "done"
        self.progress.update(self.task, description=f"step {step.index:>3} {what[:48]:<48} {step.outcome}")

    def on_event(self, kind: str, payload: Mapping[str, object]) -> None:
        if kind == "fastener-outcome":
            self.progress.advance(self.task)


def summary(
    trace: Trace, facts: Sequence[FastenerFact] = (), truth_misjudged: int | None = None
) -> dict[str, object]:
    """Return the ``--json`` summary of a run (``status`` is the run's, as in every ``--json``).

    With the simulator's ``facts``, each fastener also carries its truth (thread state, fault, in
    the bin) and the summary counts the false removals: reported removed, not in the bin, and
    (``truth_misjudged``) the decided facts the truth contradicted (docs/cross-validation.md).
    """
    truth = {f.fastener_id: f for f in facts}
    fasteners: list[dict[str, object]] = []
    for f in trace.fasteners:
        row: dict[str, object] = {
            name: getattr(f, name).value if name == "outcome" else getattr(f, name) for name in SUMMARY_FIELDS
        }
        if (fact := truth.get(f.id)) is not None:
            row["truth"] = {"state": fact.true_state, "fault": fact.true_fault, "in_bin": fact.in_bin}
        fasteners.append(row)
    out: dict[str, object] = {
        "status": trace.status.value,
        "scenario": trace.scenario,
        "seed": trace.seed,
        "fasteners": fasteners,
    }
    if facts:
        out["false_removals"] = sum(f.false_removal for f in facts)
    if truth_misjudged is not None:
        out["truth_misjudgments"] = truth_misjudged
    return out | {
        "removed": trace.removed,
        "handed_over": trace.handed_over,
        "replans": trace.replans,
        "misjudgments": trace.misjudgments,
        "disagreements": trace.disagreements,
        "sensing_actions": trace.sensing_actions,
        "sim_seconds": trace.sim_seconds,
        "wall_seconds": trace.wall_seconds,
    }


def default_trace_path(scenario_name: str, seed: int) -> Path:
    """Return ``traces/<scenario>-seed<N>.json``."""
    return Path("traces") / f"{scenario_name}-seed{seed}.json"


def run(
    scenario: Annotated[str, typer.Argument(help="library scenario name (e.g. pack16) or a YAML file")],
    seed: Annotated[int | None, typer.Option(help="seed (default: the scenario's)")] = None,
    trace_file: Annotated[
        Path | None, typer.Option("--trace", help="trace JSON path (default traces/SCENARIO-seedN.json)")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print the run summary as JSON")] = False,
    grounding: Annotated[
        str, typer.Option(help="predicate groundings: neural (torch models) or geometric (hand-set rules)")
    ] = "neural",
) -> None:
    """Unfasten a simulated pack: plan, dispatch each action to its robot skill, re-ground, replan."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from api.campaign.fastener_facts import facts_of
    from api.perception_audit import truth_misjudgments
    from api.telemetry_files import TelemetryFiles, telemetry_dir
    from api.trace_summary import print_summary, write_trace
    from domain.errors import UnfastenError, lookup
    from planner.run_record import record_path
    from planner.trace import RunStatus
    from predicates.grounding import GROUNDING_MODES
    from sim.scenario import load_scenario

    try:
        lookup({m: m for m in GROUNDING_MODES}, grounding, "grounding mode")
        world = load_scenario(scenario)
    except UnfastenError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    from api.run_program import run_scenario  # the simulator loads here, once the scenario is valid

    seed = world.seed if seed is None else seed
    path = trace_file or default_trace_path(world.name, seed)
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=Console(stderr=True), transient=True, disable=as_json) as progress:
        task = progress.add_task("building the world", total=len(world.fasteners))
        observer = TelemetryFiles(telemetry_dir(path), _Progress(progress, task))
        result = run_scenario(world, seed, observer=observer, grounding=grounding)
    trace = result.trace
    write_trace(trace, path)
    if result.record is not None:
        result.record.write(record_path(path))  # what `unfasten replay` re-decides from
    facts = facts_of(world, result) if result.truth is not None else ()
    if as_json:
        misjudged = len(truth_misjudgments(trace, result.truths)) if result.truths else None
        typer.echo(json.dumps(summary(trace, facts, misjudged)))
    else:
        console = Console(width=150)
        print_summary(trace, console, str(path))
        if facts:
            wrong = [f.fastener_id for f in facts if f.false_removal]
            console.print(f"simulator truth: {len(wrong)} false removal(s) {' '.join(wrong)}".rstrip(),
                          highlight=False)
        console.print(f"viewer: {path.with_suffix('.html').resolve().as_uri()}", highlight=False)
    pending = len(trace.fasteners) - trace.removed - trace.handed_over
    if pending or trace.status is not RunStatus.COMPLETED:
        raise typer.Exit(1)  # a hand-over is an honest outcome; an unfinished run is a failure


def scenarios(
    as_json: Annotated[bool, typer.Option("--json", help="print the library as JSON")] = False,
) -> None:
    """List the scenario library: name, fasteners, and what each one is for."""
    from sim.scenario import library, load_scenario

    rows = []
    for name in library():
        world = load_scenario(name)
        described = " ".join(world.description.split())
        rows.append(
            {"name": name, "fasteners": len(world.fasteners), "seed": world.seed, "description": described}
        )
    if as_json:
        typer.echo(json.dumps({"status": "ok", "scenarios": rows}))
        return
    width = max(len(str(r["name"])) for r in rows)
    for r in rows:
        typer.echo(f"{r['name']:<{width}}  {r['fasteners']:>3} fasteners  {r['description']}")


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``run`` and ``scenarios`` to the app."""
    del bench
    app.command("run")(run)
    app.command("scenarios")(scenarios)

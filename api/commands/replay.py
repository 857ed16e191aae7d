"""``unfasten replay`` (re-decide a recorded run) and ``unfasten golden update`` (rewrite golden traces).

Heavy modules (the planner, the groundings, the simulator) are imported inside the commands.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer


def replay(
    trace_file: Annotated[
        Path, typer.Argument(help="a trace JSON written by `unfasten run` (its record beside it)")
    ],
    physics: Annotated[
        bool, typer.Option("--physics", help="run scenario and seed again; compare world state hashes too")
    ] = False,
    grounding: Annotated[
        str | None, typer.Option(help="re-decide with these groundings (default: the recorded ones)")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Re-decide a recorded run with the current groundings and planner; exit 1 at the first divergence."""
    from domain.errors import UnfastenError, lookup
    from planner.run_record import RunRecord, record_path
    from planner.trace import Trace
    from predicates.grounding import GROUNDING_MODES

    try:
        if grounding is not None:
            lookup({m: m for m in GROUNDING_MODES}, grounding, "grounding mode")
        try:
            trace = Trace.model_validate_json(trace_file.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise UnfastenError(f"{trace_file}: not a readable trace ({str(exc).splitlines()[0]})") from exc
        record = RunRecord.read(record_path(trace_file))
    except UnfastenError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    from api.replay import replay_decisions, replay_physics

    if physics:
        result = replay_physics(trace, record)
    else:
        result = replay_decisions(trace, record, grounding=grounding)
    steps = len(result.trace.steps)
    if as_json:
        typer.echo(json.dumps({
            "status": "same" if result.same else "diverged",
            "mode": "physics" if physics else "decisions",
            "steps": steps,
            "seconds": round(result.seconds, 3),
            "changes": result.changes,
            "divergence": None if result.divergence is None else result.divergence.render(),
        }))
    else:
        for change in result.changes:
            typer.echo(f"changed since recording: {change}")
        if result.divergence is None:
            same = "same world states and decisions" if physics else "same decisions"
            typer.echo(f"{same}: {steps} steps in {result.seconds:.2f} s ({trace_file})")
        else:
            typer.echo(result.divergence.render())
    if not result.same:
        raise typer.Exit(1)


def golden_update(
    scenarios: Annotated[list[str] | None, typer.Argument(help="library scenarios (default: all)")] = None,
) -> None:
    """Run library scenarios on their seeds and rewrite their golden traces; print what changed."""
    from api.golden import update_golden
    from domain.errors import UnfastenError

    try:
        changes = update_golden(scenarios or None)
    except UnfastenError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    for change in changes:
        typer.echo(f"{change.scenario}: {change.change}  ({change.path})")


def golden_warm(
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Solve the library's plan templates into the persistent store (make install runs this)."""
    from api.golden import warm_templates

    warming = warm_templates()
    if as_json:
        typer.echo(json.dumps({
            "traces": warming.traces, "templates": warming.templates, "added": warming.added,
            "diverged": list(warming.diverged), "seconds": round(warming.seconds, 2),
        }))
        return
    stored = ", ".join(f"{engine}: {n} (+{warming.added[engine]})" for engine, n in warming.templates.items())
    typer.echo(f"template store warmed from {warming.traces} golden traces in {warming.seconds:.1f} s: "
               f"{stored}")
    for name in warming.diverged:
        typer.echo(f"note: {name} decides differently now (run `unfasten golden update`)")


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``replay`` and the ``golden`` group to the app."""
    del bench
    app.command("replay")(replay)
    golden = typer.Typer(help="Golden traces (tests/golden/): recorded runs that CI replays.")
    golden.command("update")(golden_update)
    golden.command("warm")(golden_warm)
    app.add_typer(golden, name="golden")

"""``unfasten train MODEL``: generate labelled simulator data, train, calibrate, write weights and card.

With ``--from-runs DIR`` (repeatable): learn from recorded runs instead — label their evidence, merge
it with the synthetic set, train a candidate, store it as a new version and promote it only if the
gate accepts it (docs/learning.md). Exit 0 when it was promoted (or judged acceptable with
``--no-promote``), 1 when the gate refused it, 2 for usage errors and unreadable records.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

MODEL_HELP = "model name (e.g. contact-state) or a PDDL predicate it grounds"
N_HELP = "labelled samples (default: the recipe's)"
OUT_HELP = "write weights and card here (default predicates/weights); with --from-runs, the versions' folder"
RUNS_HELP = "a folder of run records (searched recursively), a record, or a trace beside one; repeatable"
JSON_HELP = "print the model card (with --from-runs, the round) as JSON"
GOLDEN_HELP = "golden traces the gate replays (default tests/golden)"
EPOCHS_HELP = "training epochs (default: the trainer's)"
LABELS_HELP = "next-event (by what the following dispatches showed) or sim-truth (simulated runs run again)"


def train(
    model: Annotated[str, typer.Argument(help=MODEL_HELP)],
    n: Annotated[int | None, typer.Option("--n", min=10, help=N_HELP)] = None,
    seed: Annotated[int | None, typer.Option(help="seed of the data recipe (default: the card's)")] = None,
    out: Annotated[Path | None, typer.Option(help=OUT_HELP)] = None,
    from_runs: Annotated[list[str] | None, typer.Option("--from-runs", help=RUNS_HELP)] = None,
    labels: Annotated[str, typer.Option(help=LABELS_HELP)] = "next-event",
    golden: Annotated[Path | None, typer.Option(help=GOLDEN_HELP)] = None,
    held_out: Annotated[int, typer.Option("--held-out", min=10, help="held-out samples per condition")] = 400,
    epochs: Annotated[int | None, typer.Option(min=1, help=EPOCHS_HELP)] = None,
    promote: Annotated[bool, typer.Option(help="promote the candidate when the gate accepts it")] = True,
    warm_start: Annotated[bool, typer.Option(
        help="with --from-runs: fine-tune the promoted version on the merged set instead of training "
             "fresh weights (contact-state)")] = False,
    as_json: Annotated[bool, typer.Option("--json", help=JSON_HELP)] = False,
) -> None:
    """Train one neural grounding on simulator data (or recorded runs); write its weights and model card."""
    from api.bench.report import progress_printer
    from api.training.trainer import trainer_for
    from domain.errors import UnknownNameError

    try:
        trainer = trainer_for(model)
    except UnknownNameError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    if from_runs:
        from api.training.learning_round import RoundOptions
        from api.training.run_learning import Labels
        from domain.errors import lookup
        from predicates.model_card import WEIGHTS_DIR

        try:
            chosen = lookup({m.value: m for m in Labels}, labels, "labelling")
        except UnknownNameError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(2) from exc
        options = RoundOptions(
            weights_dir=out or WEIGHTS_DIR, golden_dir=golden or RoundOptions.golden_dir, labels=chosen,
            samples=n, seed=seed, held_out=held_out, epochs=epochs, promote=promote, warm_start=warm_start,
        )
        _learn(trainer.name, from_runs, options, as_json)
        return
    samples = trainer.default_samples if n is None else n
    recipe_seed = trainer.default_seed if seed is None else seed
    card = trainer.run(samples, recipe_seed, out, progress_printer(not as_json))
    dump = getattr(card, "model_dump", None)
    payload = dump() if callable(dump) else {}
    if as_json:
        typer.echo(json.dumps({"status": "ok", "card": payload}))
    else:
        metrics = payload.get("metrics", {})
        shown = ", ".join(f"{k} {v:.4g}" for k, v in sorted(metrics.items()))
        typer.echo(f"{trainer.name} v{payload.get('version', '?')}: {shown}")


def _learn(model: str, sources: list[str], options: Any, as_json: bool) -> None:
    """Run one learning round and print it; exit 1 when the gate refused the candidate."""
    from api.bench.report import progress_printer
    from api.training.learning_round import learn_from_runs
    from domain.errors import UnfastenError

    try:
        result = learn_from_runs(model, sources, options, progress=progress_printer(not as_json))
    except UnfastenError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    if as_json:
        typer.echo(json.dumps(_round_json(result)))
    else:
        typer.echo(_round_text(result))
    if not result.report.accepted:
        raise typer.Exit(1)


def _round_json(result: Any) -> dict[str, Any]:
    runs = result.runs
    return {
        "status": "promoted" if result.promoted else result.report.verdict.value,
        "version": result.version.label,
        "card": result.card.model_dump(),
        "run_samples": {"labels": dict(runs.labels), "label_sources": dict(runs.label_sources),
                        "skipped": dict(runs.skipped), "agreement": dict(runs.agreement),
                        "truth_notes": list(runs.truth_notes)},
        "report": result.report.to_json(),
    }


def _round_text(result: Any) -> str:
    runs = result.runs
    lines = [f"{result.model} {result.version.label} (v{result.card.version}): "
             f"{len(runs.samples)} run samples {dict(runs.labels)} by {dict(runs.label_sources)}"]
    lines += [f"  unlabelled: {count} × {why}" for why, count in sorted(runs.skipped.items())]
    if runs.agreement:
        lines.append(f"  next-event label → simulator truth: {dict(runs.agreement)}")
    lines += [f"  {note}" for note in runs.truth_notes]
    lines.append(result.report.render())
    state = "promoted" if result.promoted else "kept as a version, not promoted"
    lines.append(f"{result.model} {result.version.label}: {state}")
    return "\n".join(lines)


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``train`` to the app."""
    del bench
    app.command("train")(train)

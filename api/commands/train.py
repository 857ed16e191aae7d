"""``unfasten train MODEL``: generate labelled simulator data, train, calibrate, write weights and card."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

MODEL_HELP = "model name (e.g. contact-state) or a PDDL predicate it grounds"
N_HELP = "labelled samples (default: the recipe's)"
OUT_HELP = "write weights and card here (default predicates/weights)"


def train(
    model: Annotated[str, typer.Argument(help=MODEL_HELP)],
    n: Annotated[int | None, typer.Option("--n", min=10, help=N_HELP)] = None,
    seed: Annotated[int | None, typer.Option(help="seed of the data recipe (default: the card's)")] = None,
    out: Annotated[Path | None, typer.Option(help=OUT_HELP)] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print the model card as JSON")] = False,
) -> None:
    """Train one neural grounding on simulator data and write its weights and model card."""
    from api.bench.report import progress_printer
    from api.training.trainer import trainer_for
    from domain.errors import UnknownNameError

    try:
        trainer = trainer_for(model)
    except UnknownNameError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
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


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``train`` to the app."""
    del bench
    app.command("train")(train)

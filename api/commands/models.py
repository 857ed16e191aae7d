"""``unfasten models list|rollback``: the versions of each model, and going back to an earlier one.

Versions and promotion live in :mod:`predicates.model_versions` (docs/learning.md). ``rollback``
promotes again the version promoted before the current one (or the one named); only versions
that were promoted once can be rolled back to.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import Annotated, Any

import typer

DIR_HELP = "the weights folder (default predicates/weights)"
VERSION_HELP = "the version to go back to (default: the one promoted before the current)"
JsonOption = Annotated[bool, typer.Option("--json", help="print one JSON object")]
DirOption = Annotated[Path | None, typer.Option("--weights-dir", help=DIR_HELP)]


def models_list(
    model: Annotated[str | None, typer.Argument(help="one model (default: every model)")] = None,
    weights_dir: DirOption = None,
    as_json: JsonOption = False,
) -> None:
    """List each model's versions: which is promoted, what made each, what the gate decided."""
    from domain.errors import UnfastenError, lookup
    from predicates.model_card import WEIGHTS_DIR
    from predicates.model_versions import ModelVersions, catalogued_models

    folder = weights_dir or WEIGHTS_DIR
    known = {name: name for name in catalogued_models(folder)}
    try:
        names = [lookup(known, model, "model")] if model else list(known)
        rows = [_model_rows(ModelVersions(name, folder)) for name in names]
    except (UnfastenError, OSError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    if as_json:
        typer.echo(json.dumps({"status": "ok", "models": rows}))
        return
    for row in rows:
        promoted = row["promoted"] or "(no versions yet: the current files)"
        typer.echo(f"{row['model']}: promoted {promoted} — loads v{row['current_card']}")
        for v in row["versions"]:
            mark = "*" if v["label"] == row["promoted"] else " "
            typer.echo(f"  {mark} {v['label']:<4} v{v['card_version']:<14} {v['decision']:<15} "
                       f"{v['created']}  {v['note']}")


def _model_rows(versions: Any) -> dict[str, Any]:
    from predicates.model_card import ModelCard

    catalogue = versions.catalogue()
    card: ModelCard = versions.current_card()
    return {
        "model": versions.name,
        "promoted": catalogue.promoted if versions.current_label() else None,
        "current_card": card.version,
        "rollback_targets": versions.rollback_targets(catalogue),
        "versions": [asdict(v) for v in catalogue.versions],
        "history": [asdict(e) for e in catalogue.history],
    }


def models_rollback(
    model: Annotated[str, typer.Argument(help="the model, e.g. contact-state")],
    version: Annotated[str | None, typer.Argument(help=VERSION_HELP)] = None,
    weights_dir: DirOption = None,
    as_json: JsonOption = False,
) -> None:
    """Promote again an earlier promoted version of a model (the one before the current by default)."""
    from api.training.trainer import trainer_for
    from domain.errors import UnfastenError
    from predicates.model_card import WEIGHTS_DIR
    from predicates.model_versions import ModelVersions

    try:
        name = trainer_for(model).name
        entry = ModelVersions(name, weights_dir or WEIGHTS_DIR).rollback(version)
    except (UnfastenError, OSError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    if as_json:
        typer.echo(json.dumps({"status": "ok", "model": name, **asdict(entry)}))
    else:
        typer.echo(f"{name}: {entry.version} promoted again (was {entry.previous})")


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add the ``models`` group (list, rollback) to the app."""
    del bench
    models = typer.Typer(help="Model versions: list them, roll back to an earlier one.", no_args_is_help=True)
    models.command("list")(models_list)
    models.command("rollback")(models_rollback)
    app.add_typer(models, name="models")

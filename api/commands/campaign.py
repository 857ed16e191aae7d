"""``unfasten campaign``: many scenarios × seeds on a process pool or Ray, into a store, with a report.

The simulator, the store, Ray and plotly are imported inside the command, so ``unfasten --help``
stays fast (docs/campaigns.md).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

if TYPE_CHECKING:
    from api.campaign.comparison import Comparison
    from api.campaign.results_store import CampaignStore
    from api.campaign.runner import CampaignOutcome
    from api.campaign.tasks import CampaignTask
    from sim.pack_generator import PackRecipe

DEFAULT_STORE = "runs/campaign.sqlite"


def store_url(text: str) -> str:
    """Return a SQLAlchemy URL: ``text`` itself, or a SQLite URL when it is a plain file path."""
    return text if "://" in text else f"sqlite:///{text}"


def fastener_range(text: str) -> tuple[int, int]:
    """Parse ``4-64`` (or ``8``) into the recipe's (fewest, most) fasteners per generated pack."""
    low, _, high = text.partition("-")
    first, last = int(low), int(high or low)
    if not 1 <= first <= last:
        raise ValueError(f"not a fastener range: {text!r} (want e.g. 4-64)")
    return first, last


def size_list(text: str) -> tuple[str, ...]:
    """Parse ``M5,M8,M24`` into ISO sizes; raise ``UnknownNameError`` (did you mean) on a typo."""
    from domain.iso_hex import hex_size

    sizes = tuple(part.strip() for part in text.split(",") if part.strip())
    if not sizes:
        raise ValueError(f"no ISO size in {text!r}: give e.g. M5,M8,M24")
    for size in sizes:
        hex_size(size)
    return sizes


def campaign(
    scenarios: Annotated[
        list[str] | None, typer.Argument(help="library scenario names or scenario files")
    ] = None,
    generate: Annotated[int, typer.Option(help="also run N generated packs", min=0)] = 0,
    family_seed: Annotated[int, typer.Option(help="family seed of the generated packs")] = 0,
    pack_fasteners: Annotated[str, typer.Option(help="fasteners per generated pack, MIN-MAX")] = "4-64",
    screw_sizes: Annotated[str | None, typer.Option(
        help="ISO sizes of the generated packs' screws, e.g. M5,M8,M16,M24 (default M5-M12)")] = None,
    nut_sizes: Annotated[str | None, typer.Option(
        help="ISO sizes of the generated packs' nuts, e.g. M5,M12,M24 (default M6-M12)")] = None,
    drift: Annotated[float, typer.Option(
        help="condition drift of the generated packs, 0-1: 0 today's packs; higher moves the camera's light, "
             "depth and force noise, cover colours, clutter and friction away from what the models were "
             "trained on (docs/campaigns.md)", min=0.0, max=1.0,
    )] = 0.0,
    seeds: Annotated[int, typer.Option(help="seeds per scenario", min=1)] = 1,
    first_seed: Annotated[int, typer.Option(help="the first seed (seeds are consecutive)")] = 0,
    workers: Annotated[
        int, typer.Option(help="local worker processes (or Ray CPUs with --ray auto)", min=1)
    ] = 2,
    ray_address: Annotated[
        str | None, typer.Option("--ray", help="run on Ray: 'auto' (local) or a cluster ADDRESS")
    ] = None,
    report: Annotated[Path | None, typer.Option(help="write REPORT.md and index.html into DIR")] = None,
    store: Annotated[str, typer.Option(help="SQLAlchemy URL or SQLite file of the results")] = DEFAULT_STORE,
    grounding: Annotated[str, typer.Option(help="predicate groundings: neural or geometric")] = "neural",
    name: Annotated[str, typer.Option(help="campaign label stored with each task")] = "campaign",
    baseline: Annotated[
        str | None,
        typer.Option(help="print a before/after table against the tasks stored under this campaign label "
                          "(the same packs, seeds and groundings; e.g. before a learning round)"),
    ] = None,
    records: Annotated[
        Path | None,
        typer.Option(help="keep each run's trace and record in DIR (to learn from: train --from-runs DIR)"),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Run scenarios × seeds in parallel; store each fastener's truth beside its outcome; report.

    --drift keeps a generated pack's fasteners and moves its light, noise, colours, clutter and friction.
    """
    from domain.errors import UnfastenError

    try:
        recipe = _recipe(pack_fasteners, drift, screw_sizes, nut_sizes)
        tasks = _tasks(scenarios or [], generate, family_seed, recipe, seeds, first_seed, grounding)
        if records is not None:
            tasks = [dataclasses.replace(t, records=str(records.resolve())) for t in tasks]
        if not tasks and report is None:
            raise UnfastenError("nothing to run: give scenarios or --generate N (or --report DIR alone)")
        from api.campaign.results_store import open_store

        results = open_store(store_url(store))
        outcome = _run(tasks, results, workers, ray_address, name, as_json) if tasks else None
    except (UnfastenError, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    keys = [t.key for t in tasks] or None
    try:
        versus = _comparison(results, baseline, keys, name) if baseline is not None else None
    except UnfastenError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    false_removals = _report(results, keys, report, name, outcome, as_json, versus)
    if outcome is not None and (outcome.failed or outcome.interrupted) or false_removals:
        raise typer.Exit(1)


def _recipe(
    pack_fasteners: str, drift: float, screw_sizes: str | None, nut_sizes: str | None
) -> PackRecipe:
    """Return the generated packs' recipe; raise ``UnfastenError``/``ValueError`` on bad input."""
    from sim.pack_generator import PackRecipe

    recipe = PackRecipe(fasteners=fastener_range(pack_fasteners), drift=drift)
    if screw_sizes is not None:
        recipe = dataclasses.replace(recipe, screw_sizes=size_list(screw_sizes))
    if nut_sizes is not None:
        recipe = dataclasses.replace(recipe, nut_sizes=size_list(nut_sizes))
    return recipe


def _tasks(
    names: list[str],
    generate: int,
    family_seed: int,
    recipe: PackRecipe,
    seeds: int,
    first_seed: int,
    grounding: str,
) -> list[CampaignTask]:
    """Build the task list; raise ``UnfastenError``/``ValueError`` on bad input before any work."""
    from api.campaign.tasks import generated_scenarios, named_scenarios, seed_range, tasks_for
    from domain.errors import lookup
    from predicates.grounding import GROUNDING_MODES

    lookup({m: m for m in GROUNDING_MODES}, grounding, "grounding mode")
    worlds = named_scenarios(names)
    if generate:
        worlds += generated_scenarios(generate, family_seed, recipe)
    return tasks_for(worlds, seed_range(seeds, first_seed), grounding)


def _run(
    tasks: list[CampaignTask],
    store: CampaignStore,
    workers: int,
    ray_address: str | None,
    name: str,
    quiet: bool,
) -> CampaignOutcome:
    from api.campaign.backends import make_backend
    from api.campaign.progress_bar import CampaignProgressBar
    from api.campaign.runner import CampaignOutcome, run_campaign

    keys = {t.key for t in tasks}
    if store.done_keys(keys) == keys:  # nothing to run: start no workers (and no Ray)
        outcome = CampaignOutcome(len(keys), len(keys), 0, 0, 0, 0, 0.0, interrupted=False)
    else:
        backend = make_backend(workers, ray_address)
        with CampaignProgressBar(enabled=not quiet) as bar:
            outcome = run_campaign(tasks, store, backend, bar, name)
    if not quiet:
        where = f"Ray ({ray_address})" if ray_address else f"{workers} local worker(s)"
        typer.echo(
            f"{outcome.done} task(s) run on {where}, {outcome.skipped} skipped, {outcome.failed} failed"
            f"{' (interrupted)' if outcome.interrupted else ''}: {outcome.fasteners} fasteners in "
            f"{outcome.wall_seconds:.1f} s ({outcome.fasteners_per_minute:.1f} fasteners/min)"
        )
    return outcome


def _comparison(store: CampaignStore, baseline: str, keys: list[str] | None, name: str) -> Comparison:
    """Compare the campaign's tasks (all the store holds without tasks) with the baseline label's."""
    from api.campaign.comparison import compare

    return compare(store, baseline, keys if keys is not None else store.campaign_keys(name), name)


def _report(
    store: CampaignStore,
    keys: list[str] | None,
    directory: Path | None,
    name: str,
    outcome: CampaignOutcome | None,
    as_json: bool,
    versus: Comparison | None = None,
) -> int:
    """Print the headline (and the before/after table; write the report folder); return false removals."""
    from rich.console import Console

    from api.campaign.report import print_comparison, print_headline, write_report
    from api.campaign.summary import summarise

    summary = summarise(store.rows(keys))
    paths = write_report(summary, directory, name, versus) if directory is not None else []
    if as_json:
        payload: dict[str, object] = {
            "status": "ok" if summary.headline.false_removals == 0 else "false-removals",
            "headline": summary.headline.as_dict(),
            "report": [str(p) for p in paths],
        }
        if outcome is not None:
            payload["run"] = {
                "total": outcome.total,
                "skipped": outcome.skipped,
                "done": outcome.done,
                "failed": outcome.failed,
                "interrupted": outcome.interrupted,
                "wall_seconds": round(outcome.wall_seconds, 3),
                "fasteners_per_minute": round(outcome.fasteners_per_minute, 3),
            }
        if versus is not None:
            payload["comparison"] = versus.as_dict()
        typer.echo(json.dumps(payload))
    else:
        console = Console(width=120)
        print_headline(summary.headline, console, name)
        if versus is not None:
            print_comparison(versus, console)
        for path in paths:
            console.print(f"report: {path.resolve().as_uri()}", highlight=False)
    return summary.headline.false_removals


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``campaign`` to the app."""
    del bench
    app.command("campaign")(campaign)

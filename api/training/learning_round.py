"""One learning round: recorded runs → labelled samples + synthetic set → candidate → gate → version.

``unfasten train MODEL --from-runs DIR`` (docs/learning.md): read the records, label their
evidence (:class:`~api.training.run_learning.RunLearner`), merge with the synthetic set of the
promoted version's recipe, train a candidate, store it as a new version beside the others
(:class:`~predicates.model_versions.ModelVersions`), judge it (:mod:`api.training.promotion`) and
promote it only if the gate accepts. Nothing the loaders read changes unless it is promoted.
"""

from __future__ import annotations

import dataclasses
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

from api.golden import GOLDEN_DIR, golden_traces
from api.training.promotion import PromotionReport, compare_golden, compare_held_out, gate
from api.training.run_learning import Labels, RoundSpec, RunLearner, RunSamples
from api.training.run_records import read_runs
from api.training.trainer import Progress, trainer_for
from domain.errors import RecordError, UnfastenError
from predicates.model_card import WEIGHTS_DIR, ModelCard
from predicates.model_versions import ModelVersions, Version

REPO_GOLDEN = Path(__file__).resolve().parents[2] / GOLDEN_DIR
HELD_OUT = 400  # samples per held-out condition: the bench's default


@dataclass(frozen=True)
class RoundOptions:
    """How a round runs: where the versions live, the gate's golden records, sizes and seeds."""

    weights_dir: Path = WEIGHTS_DIR
    golden_dir: Path = REPO_GOLDEN
    labels: Labels = Labels.NEXT_EVENT
    samples: int | None = None  # synthetic samples (default: the promoted version's recipe)
    seed: int | None = None  # recipe seed (default: the promoted version's)
    held_out: int = HELD_OUT
    epochs: int | None = None
    run_weight: int = 4
    promote: bool = True
    warm_start: bool = False  # fine-tune the promoted version instead of training from scratch


@dataclass(frozen=True)
class RoundResult:
    """What a round made: the stored version, its card, the run samples and the gate's report."""

    model: str
    version: Version
    card: ModelCard
    runs: RunSamples[Any]
    report: PromotionReport
    promoted: bool


def learn_from_runs(model: str, sources: Sequence[str], options: RoundOptions = RoundOptions(),
                    learner: RunLearner[Any] | None = None,
                    progress: Progress = lambda _: None) -> RoundResult:
    """Run one learning round of ``model`` on the records of ``sources``."""
    trainer = trainer_for(model)
    chosen = learner or cast(RunLearner[Any], trainer.learner())
    golden = golden_traces(options.golden_dir)
    if not golden:
        raise RecordError(f"{options.golden_dir}: no golden traces with records (the gate replays them)")
    if options.warm_start and not chosen.fine_tunes:
        raise UnfastenError(f"{trainer.name} cannot be fine-tuned (--warm-start): its trainer starts "
                            "from fresh weights only")
    runs = read_runs(sources)
    _seed(trainer.name, options.weights_dir, progress)
    versions = ModelVersions(trainer.name, options.weights_dir)
    parent = versions.sync().promoted
    assert parent is not None  # sync archives the current files and names them promoted
    recipe = versions.current_card().recipe
    extracted = chosen.extract(runs, options.labels, progress)
    progress(f"{len(runs)} runs: {len(extracted.samples)} labelled samples {dict(extracted.labels)}, "
             f"{sum(extracted.skipped.values())} left unlabelled")
    if not extracted.samples:
        why = dict(extracted.skipped)
        raise RecordError(f"no labelled {trainer.name} evidence in {len(runs)} runs: {why}")
    spec = _spec(trainer.name, sources, runs_sources=[r.source() for r in runs], parent=parent,
                 label=versions.next_label(), recipe_samples=recipe.samples, recipe_seed=recipe.seed,
                 options=options)
    if options.warm_start:
        spec = dataclasses.replace(spec, warm_start=versions.directory(parent),
                                   command=spec.command + " --warm-start")
    synthetic = chosen.synthetic(spec.synthetic, spec.seed, progress)
    candidate = chosen.train(synthetic, extracted, spec, progress)
    version = versions.add(candidate.card, candidate.weights, parent, note=f"from {len(runs)} recorded runs")
    report = _judge(chosen, versions, parent, version.label, golden, options, progress)
    versions.judge(version.label, report.accepted, "; ".join(report.reasons), report.to_json())
    promoted = report.accepted and options.promote
    if promoted:
        versions.promote(version.label, report.reasons[0])
    stored = versions.version(version.label)
    return RoundResult(trainer.name, stored, candidate.card, extracted, report, promoted)


def _spec(name: str, sources: Sequence[str], runs_sources: list[str], parent: str, label: str,
          recipe_samples: int, recipe_seed: int, options: RoundOptions) -> RoundSpec:
    samples = recipe_samples if options.samples is None else options.samples
    seed = recipe_seed if options.seed is None else options.seed
    command = (f"unfasten train {name} --from-runs {' --from-runs '.join(sources)} --n {samples} "
               f"--seed {seed} --labels {options.labels.value}")
    return RoundSpec(seed, samples, label, parent, tuple(runs_sources), command, options.epochs,
                     options.run_weight)


def _judge(learner: RunLearner[Any], versions: ModelVersions, parent: str, label: str, golden: list[Path],
           options: RoundOptions, progress: Progress) -> PromotionReport:
    current, candidate = versions.directory(parent), versions.directory(label)
    held_out = compare_held_out(learner, current, candidate, learner.held_out(options.held_out, progress))
    replays = compare_golden(learner, current, candidate, options.weights_dir, golden, progress)
    return gate(versions.name, label, parent, held_out, replays)


def _seed(name: str, weights_dir: Path, progress: Progress) -> None:
    """Give a weights folder without the model's current files the shipped ones (a trial round elsewhere)."""
    if (weights_dir / f"{name}.json").exists() or weights_dir == WEIGHTS_DIR:
        return
    card = ModelCard.read(name)
    weights_dir.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(WEIGHTS_DIR / f"{name}.json", weights_dir / f"{name}.json")
    shutil.copyfile(WEIGHTS_DIR / card.weights_file, weights_dir / card.weights_file)
    progress(f"{weights_dir}: started from the shipped {name} v{card.version}")

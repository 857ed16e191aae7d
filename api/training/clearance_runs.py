"""Target-clear samples from recorded runs, labelled by what happened next or by the simulator's truth.

Every ``locate`` (and, on cells that re-view, ``push``) stored the camera's
:class:`~domain.evidence.ClearanceEvidence` around the head. One *view* lasts until the next
locate or push of that fastener. The record does not hold the truth, so a view is labelled by
what happened before the next one (docs/learning.md):

* **clear** — the tool reached the head: a contact after it was success or part
  (:mod:`api.training.contact_runs`), or an unfasten carried torque (a nut turned off by the
  gripper included). A cable the descending socket shoved aside also ends "clear": the
  simulator's truth corrects such labels where it is asked for.
* a push coming next is the grounding's own call, not a confirmation, and a fastener handed over
  before the tool reached it confirms nothing: both leave the view unlabelled, counted by reason.

No next event confirms an obstruction, so obstructed views come from the simulator's truth
(:attr:`~api.training.run_learning.Labels.SIM_TRUTH`: the covered fraction of the tool footprint,
:func:`api.training.clearance_scenes.covered_fraction`, the training labels' rule) and from the
synthetic set.
"""

from __future__ import annotations

import hashlib
import math
import tempfile
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from api.bench.target_clear_bench import CONDITIONS
from api.training.clearance_scenes import COVERED, ClearanceSample, ClearanceScenes, covered_fraction
from api.training.contact_runs import HELD_OUT_SEED, TORQUE_FAULTS, contacts, label_by_next_events
from api.training.physics_truth import TruthAlong, truth_along
from api.training.run_learning import Candidate, HeldOutScore, Labels, RoundSpec, RunSamples
from api.training.run_records import RecordedRun
from api.training.target_clear import EPOCHS, SPLIT, card_of, fit_calibrated, metrics, split
from api.training.trainer import Progress
from domain.evidence import ClearanceEvidence
from domain.observation import ContactState
from domain.outcome import OutcomeStatus
from planner.replan_loop import Grounder
from planner.run_record import RecordedDispatch, RunRecord
from predicates.clearance.clearance_classifier import CachedClearance
from predicates.clearance.clearance_net import NAME, load_clearance_net
from predicates.contact.contact_classifier import CachedContact, ContactClassifier
from predicates.grounding import Grounder as PredicateGrounder
from predicates.grounding import contact_classifier, groundings
from predicates.model_card import RunData
from primitives.robot_executor import RobotExecutor
from sim.backend import PyBulletBackend

VIEWS = frozenset({"locate", "push"})
REACHED = frozenset({ContactState.SUCCESS, ContactState.PART})
SyntheticSet = Callable[[int, int, Progress], Sequence[ClearanceSample]]
HeldOutSet = Callable[[int, Progress], Mapping[str, Sequence[ClearanceSample]]]


@dataclass(frozen=True)
class RunClearanceSample(ClearanceSample):
    """A view from a run, with the split group of its run and fastener."""

    group: int = 0


def _evidence(dispatch: RecordedDispatch, fid: str) -> ClearanceEvidence | None:
    if dispatch.action not in VIEWS:
        return None
    return next((r.clearance_evidence for r in dispatch.outcome.readings if r.fastener_id == fid), None)


def _turned(dispatch: RecordedDispatch) -> bool:
    """Return whether a dispatch turned the fastener with torque on it (the tool was at the head)."""
    if dispatch.action != "unfasten":
        return False
    if dispatch.outcome.status is OutcomeStatus.SUCCEEDED:
        return True
    return any(r.fault in TORQUE_FAULTS for r in dispatch.outcome.readings)


def view_labels(record: RunRecord) -> list[tuple[int, str, ClearanceEvidence, bool | None, str]]:
    """Return every view as (dispatch, fastener, evidence, obstructed or None, why) by what happened next."""
    reaching: dict[str, set[int]] = {}
    for fid, found in contacts(record).items():
        label_by_next_events(found)
        reaching[fid] = {c.items[0].dispatch for c in found if c.label in REACHED}
    out = []
    for k, dispatch in enumerate(record.dispatches):
        fid = dispatch.args[-1] if dispatch.args else ""
        evidence = _evidence(dispatch, fid)
        if evidence is not None:
            obstructed, why = _next_view_event(record, k, fid, reaching.get(fid, set()))
            out.append((k, fid, evidence, obstructed, why))
    return out


def _next_view_event(record: RunRecord, k: int, fid: str, reaching: set[int]) -> tuple[bool | None, str]:
    for j in range(k + 1, len(record.dispatches)):
        later = record.dispatches[j]
        if fid not in later.args:
            continue
        if j in reaching or _turned(later):
            return False, f"the tool reached the head ({later.action})"
        if later.action == "push":
            return None, "a push came next: the grounding's own call, nothing confirmed it"
        if later.action == "locate":
            return None, "viewed again before the tool reached the head"
        if later.action == "hand-over":
            return None, "handed over before the tool reached the head"
    return None, "the run ended before the tool reached the head"


def _group(run: RecordedRun, fid: str) -> int:
    return int(hashlib.sha256(f"{run.sha256}:{fid}".encode()).hexdigest()[:7], 16)


@dataclass
class _Tally:
    samples: list[RunClearanceSample] = field(default_factory=list)
    sources: Counter[str] = field(default_factory=Counter)
    skipped: Counter[str] = field(default_factory=Counter)
    agreement: Counter[str] = field(default_factory=Counter)
    notes: list[str] = field(default_factory=list)


def _name(obstructed: bool) -> str:
    return "obstructed" if obstructed else "clear"


def run_samples(runs: Sequence[RecordedRun], labels: Labels = Labels.NEXT_EVENT,
                progress: Progress = lambda _: None) -> RunSamples[ClearanceSample]:
    """Return the labelled views of ``runs`` and what was left unlabelled, and why."""
    tally = _Tally()
    for run in runs:
        truth = _truth(run, progress) if labels is Labels.SIM_TRUTH else TruthAlong()
        if labels is Labels.SIM_TRUTH and truth.stopped:
            note = f"{run.path.name}: simulator truth for {truth.verified} dispatches; {truth.stopped}"
            tally.notes.append(note)
        for k, fid, evidence, obstructed, why in view_labels(run.record):
            covered = truth.labels.get((k, fid))
            if isinstance(covered, float) and obstructed is not None:
                tally.agreement[f"{_name(obstructed)} → {_name(covered >= COVERED)}"] += 1
            if isinstance(covered, float):
                obstructed, source = covered >= COVERED, Labels.SIM_TRUTH
            elif obstructed is not None:
                covered, source = math.nan, Labels.NEXT_EVENT
            else:
                tally.skipped[why] += 1
                continue
            tally.sources[source.value] += 1
            tally.samples.append(RunClearanceSample(evidence, obstructed, covered, _group(run, fid)))
    labelled = Counter(_name(s.obstructed) for s in tally.samples)
    return RunSamples(tuple(tally.samples), dict(labelled), dict(tally.sources), dict(tally.skipped),
                      dict(tally.agreement), tuple(tally.notes))


def _truth(run: RecordedRun, progress: Progress) -> TruthAlong:
    def read(backend: PyBulletBackend, executor: RobotExecutor,
             dispatch: RecordedDispatch) -> dict[str, float]:
        fid = dispatch.args[-1]
        return {fid: covered_fraction(backend.world, fid)}

    return truth_along(run.record, read, lambda d: bool(d.args) and _evidence(d, d.args[-1]) is not None,
                       progress)


def recipe_set(samples: int, seed: int, progress: Progress) -> Sequence[ClearanceSample]:
    """Return the training recipe's synthetic crops (condition ``training``)."""
    return ClearanceScenes(seed, "training").samples(samples, progress)


def bench_held_out(n: int, progress: Progress) -> Mapping[str, Sequence[ClearanceSample]]:
    """Return the bench's held-out crops per condition on its seed."""
    return {
        condition: ClearanceScenes(HELD_OUT_SEED + shift, condition).samples(n, progress)
        for condition, shift in CONDITIONS.items()
    }


def _split_runs(samples: Sequence[ClearanceSample], seed: int) -> dict[str, list[ClearanceSample]]:
    """Split run views by run and fastener into the training split's shares (seeded)."""
    out: dict[str, list[ClearanceSample]] = {name: [] for name in SPLIT}
    cuts = np.cumsum(list(SPLIT.values()))
    for s in samples:
        group = s.group if isinstance(s, RunClearanceSample) else 0
        draw = np.random.default_rng([seed, group]).random()
        out[list(SPLIT)[int(np.searchsorted(cuts, draw, side="right"))]].append(s)
    return out


def train_from_runs(synthetic: Sequence[ClearanceSample], runs: RunSamples[ClearanceSample], spec: RoundSpec,
                    progress: Progress) -> Candidate:
    """Train a target-clear candidate on the synthetic crops merged with the run views."""
    parts = split(synthetic, spec.seed)
    for name, views in _split_runs(runs.samples, spec.seed).items():
        parts[name] += views * (spec.run_weight if name == "train" else 1)
    progress(" · ".join(f"{k} {len(v)}" for k, v in parts.items()) + f" (run views ×{spec.run_weight})")
    fitted = fit_calibrated(parts, spec.seed, progress, spec.epochs or EPOCHS)
    with tempfile.TemporaryDirectory(prefix="unfasten-clearance-") as folder:
        path = Path(folder) / f"{NAME}.pt"
        torch.save(fitted.model.state_dict(), path)
        weights = path.read_bytes()
        card = card_of(fitted.model, path, spec.synthetic, spec.seed, fitted.temperature, fitted.scores,
                     fitted.recall, fitted.seconds)
    data = RunData(
        parent=spec.parent, sources=list(spec.sources), records=len(spec.sources), samples=len(runs.samples),
        labels=dict(runs.labels), label_sources=dict(runs.label_sources), skipped=dict(runs.skipped),
        synthetic=len(synthetic), run_weight=spec.run_weight,
    )
    version = f"{spec.label.removeprefix('v')}-{hashlib.sha256(weights).hexdigest()[:8]}"
    update = {"version": version, "command": spec.command, "runs": data}
    return Candidate(card.model_copy(update=update), weights)


def score(model_dir: Path, samples: Sequence[ClearanceSample]) -> HeldOutScore:
    """Return accuracy, ECE and the obstructed heads grounded clear by the version in ``model_dir``."""
    model = load_clearance_net(model_dir)
    p = model.clear_probabilities([s.evidence for s in samples])
    obstructed = [s.obstructed for s in samples]
    scores, _ = metrics(p, obstructed, model.clear_threshold)
    falsely_clear = int(np.sum((p >= model.clear_threshold) & np.asarray(obstructed, dtype=bool)))
    return HeldOutScore(scores["accuracy"], scores["ece"], falsely_clear, len(samples))


def _contact(weights_dir: Path) -> ContactClassifier:
    from predicates.contact.contact_net import NAME as CONTACT
    from predicates.contact.contact_net import load_contact_net

    if (weights_dir / f"{CONTACT}.json").exists():
        return CachedContact(load_contact_net(weights_dir))
    return contact_classifier("neural")


@dataclass(frozen=True)
class ClearanceLearner:
    """The target-clear model's side of learning from runs (the synthetic and held-out sets swappable)."""

    name: str = NAME
    fine_tunes: bool = False
    make_synthetic: SyntheticSet = recipe_set
    make_held_out: HeldOutSet = bench_held_out

    def extract(self, runs: Sequence[RecordedRun], labels: Labels,
                progress: Progress) -> RunSamples[ClearanceSample]:
        """Return the labelled views of ``runs``."""
        return run_samples(runs, labels, progress)

    def synthetic(self, samples: int, seed: int, progress: Progress) -> Sequence[ClearanceSample]:
        """Return the synthetic set of the recipe."""
        return self.make_synthetic(samples, seed, progress)

    def held_out(self, n: int, progress: Progress) -> Mapping[str, Sequence[ClearanceSample]]:
        """Return the fixed held-out crops per condition."""
        return self.make_held_out(n, progress)

    def train(self, synthetic: Sequence[ClearanceSample], runs: RunSamples[ClearanceSample], spec: RoundSpec,
              progress: Progress) -> Candidate:
        """Merge, fit, calibrate, choose the threshold, test."""
        return train_from_runs(synthetic, runs, spec, progress)

    def score(self, model_dir: Path, samples: Sequence[ClearanceSample]) -> HeldOutScore:
        """Score the target-clear version in ``model_dir``."""
        return score(model_dir, samples)

    def grounder(self, model_dir: Path, weights_dir: Path) -> Grounder:
        """Return the neural grounder with this target-clear model and ``weights_dir``'s contact model."""
        clearance = CachedClearance(load_clearance_net(model_dir))
        return PredicateGrounder(groundings(_contact(weights_dir), clearance))


LEARNER = ClearanceLearner()

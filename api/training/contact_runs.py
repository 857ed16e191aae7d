"""Contact-state samples from recorded runs, labelled by what happened next or by the simulator's truth.

Every insert, probe, fumble and re-insert stored the probe's :class:`~domain.evidence.ContactEvidence`
in its outcome (docs/replay.md, The record). One *contact* is the evidence of one sleeve placement:
an insert, fumble or re-insert and the probes after it (a probe does not move the sleeve). The
record does not hold the simulator's truth, so each contact is labelled by the dispatch that ended
it (neurosymbolic paper §III.C gives the states and the moves between them):

* **success** — ``unfasten`` came next and the socket carried torque: the head came free, or
  the thread seized or cross-threaded (a torque at the limit, a running torque far above
  nominal, both need the socket on the flats). A stripped verdict proves nothing: a socket that
  never coupled turns without travel too.
* **part** — ``fumble`` came next, and after it (fumbles only, no search or locate) a contact that
  is success by the rule above; the sleeve's rim came down by at least half the socket depth
  from this contact to that one: the socket had stood on the head top.
* **lost** — ``search`` came next and found the head by lateral bumps, a ``re-insert`` at its
  re-estimate became a success, and this contact's rim was below half the head height and its
  socket turned in the low-torque test (a socket on the flats does not): beside the head.

Anything else (a retract, a hand-over, a run that ended) leaves the contact unlabelled, counted
by reason. With :attr:`~api.training.run_learning.Labels.SIM_TRUTH`, a simulated run's dispatches
are run again (:mod:`api.training.physics_truth`) and each item takes the simulator's truth
(:func:`api.bench.skill_trials.true_contact`) where the world's state hash still matches; the
next-event label is kept where it does not, and the two are compared where both exist.
"""

from __future__ import annotations

import hashlib
import math
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from api.bench.contact_state_bench import CONDITIONS
from api.bench.skill_trials import true_contact
from api.training.contact_data import NOMINAL, ContactSample, cached
from api.training.contact_state import (
    EPOCHS,
    FINE_TUNE_EPOCHS,
    card_of,
    fit_calibrated,
    metrics,
    split,
    weights_of,
)
from api.training.physics_truth import TruthAlong, truth_along
from api.training.run_learning import Candidate, HeldOutScore, Labels, RoundSpec, RunSamples
from api.training.run_records import RecordedRun
from api.training.trainer import Progress
from domain.evidence import ContactEvidence
from domain.observation import ContactState, Fault
from domain.outcome import OutcomeStatus
from planner.replan_loop import Grounder
from planner.run_record import RecordedDispatch, RunRecord
from predicates.clearance.clearance_classifier import CachedClearance, ClearanceClassifier
from predicates.contact.contact_classifier import CachedContact
from predicates.contact.contact_net import NAME, load_contact_net
from predicates.contact.contact_rule import STATES, ContactRule
from predicates.grounding import THRESHOLDS, clearance_classifier, groundings
from predicates.grounding import Grounder as PredicateGrounder
from predicates.model_card import RunData
from primitives.robot_executor import RobotExecutor
from sim.backend import PyBulletBackend

CONTACT_SKILLS = frozenset({"insert", "probe", "fumble", "re-insert"})
PLACING = frozenset({"insert", "fumble", "re-insert"})  # the skills that place the sleeve anew
TORQUE_FAULTS = frozenset({Fault.SEIZED, Fault.CROSS_THREADED})
HELD_OUT_SEED = 1000  # the seed of `unfasten bench predicates` (api/bench/predicates.py)
STALL_ANGLE = ContactRule().stall_angle
RUN_GROUPS = 2**31  # run sample groups start here; synthetic placements draw theirs below
SyntheticSet = Callable[[int, int, Progress], Sequence[ContactSample]]  # (samples, seed, progress)
HeldOutSet = Callable[[int, Progress], Mapping[str, Sequence[ContactSample]]]  # (n, progress)


@dataclass(frozen=True)
class Item:
    """One evidence item a step stored: which dispatch, which screw, which skill."""

    dispatch: int
    fastener: str
    skill: str
    evidence: ContactEvidence


@dataclass
class Contact:
    """One sleeve placement: its evidence items, the dispatch that ended it, and its label."""

    fastener: str
    items: list[Item]
    ended_by: RecordedDispatch | None = None
    label: ContactState | None = None
    why: str = ""

    @property
    def last(self) -> ContactEvidence:
        """Return the placement's last (most probed) evidence."""
        return self.items[-1].evidence


def contacts(record: RunRecord) -> dict[str, list[Contact]]:
    """Return each screw's contacts in the order the run made them."""
    out: dict[str, list[Contact]] = {}
    for fid in record.initial.fasteners:
        current: Contact | None = None
        found: list[Contact] = []
        for k, dispatch in enumerate(record.dispatches):
            if fid not in dispatch.args:
                continue
            evidence = _evidence(dispatch, fid)
            if dispatch.action == "probe" and current is not None and evidence is not None:
                current.items.append(Item(k, fid, dispatch.action, evidence))
                continue
            if current is not None:
                current.ended_by = dispatch
                found.append(current)
                current = None
            if evidence is not None:
                current = Contact(fid, [Item(k, fid, dispatch.action, evidence)])
        if current is not None:
            found.append(current)
        if found:
            out[fid] = found
    return out


def _evidence(dispatch: RecordedDispatch, fid: str) -> ContactEvidence | None:
    if dispatch.action not in CONTACT_SKILLS:
        return None
    return next((r.contact_evidence for r in dispatch.outcome.readings if r.fastener_id == fid), None)


def label_by_next_events(found: list[Contact]) -> None:
    """Label one screw's contacts by what happened next (module docstring), the last first."""
    for i in reversed(range(len(found))):
        contact = found[i]
        contact.label, contact.why = _next_event(found, i)


def _next_event(found: list[Contact], i: int) -> tuple[ContactState | None, str]:
    contact = found[i]
    end = contact.ended_by
    if end is None:
        return None, "the run ended before anything confirmed the contact"
    if end.action == "unfasten":
        return _by_unfasten(end)
    if end.action == "fumble":
        return _by_fumble(found, i)
    if end.action == "search":
        return _by_search(found, i)
    return None, f"{end.action} came next: it confirms no contact state"


def _by_unfasten(end: RecordedDispatch) -> tuple[ContactState | None, str]:
    if end.outcome.status is OutcomeStatus.SUCCEEDED:
        return ContactState.SUCCESS, "unfasten turned the head free"
    fault = next((r.fault for r in end.outcome.readings if r.fault is not None), None)
    if fault in TORQUE_FAULTS:
        return ContactState.SUCCESS, f"unfasten found it {fault}: the socket carried the torque"
    said = f"{end.outcome.status}{f' ({fault})' if fault else ''}"
    return None, f"unfasten {said}: no torque through the socket shown"


def _clamped_after(found: list[Contact], j: int) -> Contact | None:
    """Return the success contact reached from contact ``j`` through fumbles only, if any."""
    while j < len(found):
        if found[j].label is ContactState.SUCCESS:
            return found[j]
        end = found[j].ended_by
        if end is None or end.action != "fumble":
            return None
        j += 1
    return None


def _by_fumble(found: list[Contact], i: int) -> tuple[ContactState | None, str]:
    clamped = _clamped_after(found, i + 1)
    if clamped is None:
        return None, "fumble came next, and no confirmed clamp after it"
    drop = found[i].last.rim_offset - clamped.last.rim_offset
    if drop >= 0.5 * found[i].last.socket_depth:
        return ContactState.PART, f"after fumble the rim came down {drop * 1000:.1f} mm onto the flats"
    return None, f"fumble then a clamp, but the rim came down only {drop * 1000:.1f} mm"


def _by_search(found: list[Contact], i: int) -> tuple[ContactState | None, str]:
    end = found[i].ended_by
    assert end is not None
    if end.outcome.status is not OutcomeStatus.SUCCEEDED:
        return None, "search came next and found no head"
    reinserted = i + 1 < len(found) and found[i + 1].items[0].skill == "re-insert"
    if not reinserted or _clamped_after(found, i + 1) is None:
        return None, "search found the head, but no clamp at its re-estimate confirmed it"
    e = found[i].last
    below = e.rim_offset < -0.5 * min(e.socket_depth, e.protrusion)
    turned = max(abs(a) for a in e.turn_angles) >= STALL_ANGLE
    if below and turned:
        return ContactState.LOST, "beside the head: rim below it, socket turning, search bumped into it"
    return None, "search found the head, but the rim or the turn test says the sleeve was on it"


def _group(run: RecordedRun, fid: str) -> int:
    """Return the split group of a screw of a run: its samples stay in one part."""
    return RUN_GROUPS + int(hashlib.sha256(f"{run.sha256}:{fid}".encode()).hexdigest()[:7], 16)


@dataclass
class _Tally:
    samples: list[ContactSample] = field(default_factory=list)
    sources: Counter[str] = field(default_factory=Counter)
    skipped: Counter[str] = field(default_factory=Counter)
    agreement: Counter[str] = field(default_factory=Counter)
    notes: list[str] = field(default_factory=list)

    def result(self) -> RunSamples[ContactSample]:
        labels = Counter(s.label.value for s in self.samples)
        return RunSamples(tuple(self.samples), dict(labels), dict(self.sources), dict(self.skipped),
                          dict(self.agreement), tuple(self.notes))


def run_samples(runs: Sequence[RecordedRun], labels: Labels = Labels.NEXT_EVENT,
                progress: Progress = lambda _: None) -> RunSamples[ContactSample]:
    """Return the labelled contact samples of ``runs`` and what was left unlabelled, and why."""
    tally = _Tally()
    for run in runs:
        truth = _truth(run, progress) if labels is Labels.SIM_TRUTH else TruthAlong()
        if labels is Labels.SIM_TRUTH and truth.stopped:
            note = f"{run.path.name}: simulator truth for {truth.verified} dispatches; {truth.stopped}"
            tally.notes.append(note)
        for fid, found in contacts(run.record).items():
            label_by_next_events(found)
            size = run.record.initial.fasteners[fid].size
            for contact in found:
                for item in contact.items:
                    _add(tally, run, contact, item, truth, size)
    return tally.result()


def _add(tally: _Tally, run: RecordedRun, contact: Contact, item: Item, truth: TruthAlong, size: str) -> None:
    true = truth.labels.get((item.dispatch, item.fastener))
    if isinstance(true, ContactState) and contact.label is not None:
        tally.agreement[f"{contact.label.value} → {true.value}"] += 1
    if isinstance(true, ContactState):
        label, source = true, Labels.SIM_TRUTH
    elif contact.label is not None:
        label, source = contact.label, Labels.NEXT_EVENT
    else:
        tally.skipped[contact.why] += 1
        return
    tally.sources[source.value] += 1
    group = _group(run, item.fastener)
    tally.samples.append(ContactSample(item.evidence, label, size, math.nan, item.skill, group))


def _truth(run: RecordedRun, progress: Progress) -> TruthAlong:
    def read(backend: PyBulletBackend, executor: RobotExecutor,
             dispatch: RecordedDispatch) -> dict[str, ContactState]:
        fid = dispatch.args[-1]
        return {fid: true_contact(backend, fid, executor.config.nut_runner.sleeve_stiffness)}

    return truth_along(run.record, read, lambda d: _evidence(d, d.args[-1]) is not None, progress)


def recipe_set(samples: int, seed: int, progress: Progress) -> Sequence[ContactSample]:
    """Return the training recipe's synthetic samples (cached, api/training/contact_data.py)."""
    return cached(samples, seed, NOMINAL, progress).samples


def bench_held_out(n: int, progress: Progress) -> Mapping[str, Sequence[ContactSample]]:
    """Return the bench's held-out probes per condition (nominal, randomised) on its seed."""
    return {
        condition: cached(n, HELD_OUT_SEED + shift, randomisation, progress).samples
        for condition, (randomisation, shift) in CONDITIONS.items()
    }


@dataclass(frozen=True)
class ContactLearner:
    """The contact-state model's side of learning from runs (the synthetic and held-out sets swappable)."""

    name: str = NAME
    fine_tunes: bool = True
    make_synthetic: SyntheticSet = recipe_set
    make_held_out: HeldOutSet = bench_held_out

    def extract(self, runs: Sequence[RecordedRun], labels: Labels,
                progress: Progress) -> RunSamples[ContactSample]:
        """Return the labelled contact samples of ``runs``."""
        return run_samples(runs, labels, progress)

    def synthetic(self, samples: int, seed: int, progress: Progress) -> Sequence[ContactSample]:
        """Return the synthetic set of the recipe."""
        return self.make_synthetic(samples, seed, progress)

    def held_out(self, n: int, progress: Progress) -> Mapping[str, Sequence[ContactSample]]:
        """Return the fixed held-out probes per condition."""
        return self.make_held_out(n, progress)

    def train(self, synthetic: Sequence[ContactSample], runs: RunSamples[ContactSample], spec: RoundSpec,
              progress: Progress) -> Candidate:
        """Split the merged set by placement, repeat run samples in training, fit, calibrate, test."""
        return train_from_runs(synthetic, runs, spec, progress)

    def score(self, model_dir: Path, samples: Sequence[ContactSample]) -> HeldOutScore:
        """Score the contact-state version in ``model_dir``."""
        return score(model_dir, samples)

    def grounder(self, model_dir: Path, weights_dir: Path) -> Grounder:
        """Return the neural grounder with this contact model and ``weights_dir``'s other models."""
        contact = CachedContact(load_contact_net(model_dir))
        return PredicateGrounder(groundings(contact, _clearance(weights_dir)))


def _clearance(weights_dir: Path) -> ClearanceClassifier:
    from predicates.clearance.clearance_net import NAME as CLEARANCE
    from predicates.clearance.clearance_net import load_clearance_net

    if (weights_dir / f"{CLEARANCE}.json").exists():
        return CachedClearance(load_clearance_net(weights_dir))
    return clearance_classifier("neural")


def train_from_runs(synthetic: Sequence[ContactSample], runs: RunSamples[ContactSample], spec: RoundSpec,
                    progress: Progress) -> Candidate:
    """Train a contact-state candidate on the synthetic set merged with the run samples."""
    run_groups = {s.group for s in runs.samples}
    parts = split([*synthetic, *runs.samples], spec.seed)
    parts["train"] += [s for s in parts["train"] if s.group in run_groups] * (spec.run_weight - 1)
    progress(" · ".join(f"{k} {len(v)}" for k, v in parts.items()) + f" (run samples ×{spec.run_weight})")
    parent = None if spec.warm_start is None else load_contact_net(spec.warm_start).model
    epochs = spec.epochs or (EPOCHS if parent is None else FINE_TUNE_EPOCHS)
    fitted = fit_calibrated(parts, spec.seed, progress, epochs, parent)
    test = parts["test"]
    scores, recall = metrics(fitted.test_probs, [s.label for s in test])
    on_runs = [k for k, s in enumerate(test) if s.group in run_groups]
    if on_runs:
        run_scores, _ = metrics(fitted.test_probs[on_runs], [test[k].label for k in on_runs])
        scores |= {"runs_accuracy": run_scores["accuracy"], "runs_samples": float(len(on_runs))}
    weights = weights_of(fitted.model)
    card = card_of(fitted, weights, len(synthetic), spec.synthetic, spec.seed,
                   {**scores, "fitted_temperature": fitted.fitted_temperature}, recall)
    data = RunData(
        parent=spec.parent, sources=list(spec.sources), records=len(spec.sources), samples=len(runs.samples),
        labels=dict(runs.labels), label_sources=dict(runs.label_sources), skipped=dict(runs.skipped),
        synthetic=len(synthetic), run_weight=spec.run_weight,
    )
    number = spec.label.removeprefix("v")
    version = f"{number}-{hashlib.sha256(weights).hexdigest()[:8]}"
    card = card.model_copy(update={"version": version, "command": spec.command, "runs": data})
    return Candidate(card, weights)


def score(model_dir: Path, samples: Sequence[ContactSample]) -> HeldOutScore:
    """Return accuracy, ECE and the confident false clamps of the version in ``model_dir``."""
    model = load_contact_net(model_dir)
    probs = np.asarray([[p[s] for s in STATES] for p in (model.probabilities(x.evidence) for x in samples)])
    scores, _ = metrics(probs.reshape(-1, len(STATES)), [x.label for x in samples])
    said = probs.argmax(axis=1) if len(samples) else np.zeros(0, dtype=int)
    sure = probs.max(axis=1) >= THRESHOLDS["clamped"] if len(samples) else np.zeros(0, dtype=bool)
    wrong = np.asarray([x.label is not ContactState.SUCCESS for x in samples], dtype=bool)
    false_clamps = int(np.sum((said == STATES.index(ContactState.SUCCESS)) & sure & wrong))
    return HeldOutScore(scores["accuracy"], scores["ece"], false_clamps, len(samples))


LEARNER = ContactLearner()

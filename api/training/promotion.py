"""The promotion gate: a candidate replaces the promoted version only if it is no worse (docs/learning.md).

Two tests, both against the promoted version, both of which must pass:

1. **Held-out.** On every condition of the fixed held-out set (the bench's seed) the candidate's
   accuracy is at least the promoted version's, and it gives no more confident answers that
   would let the robot act wrongly (:class:`~api.training.run_learning.HeldOutScore`).
2. **Golden decisions.** Every golden record (``tests/golden/``, docs/replay.md) is replayed
   without physics twice, with the promoted version and with the candidate, and the decisions
   compared (:mod:`api.training.decision_changes`); any risky change — one that opens the way to
   a removal the promoted version did not open — refuses the candidate.

The report lists every changed decision, marks the risky ones, and says why it accepted or refused.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

from api.golden import read_golden
from api.replay import DecisionReplayer
from api.training.decision_changes import ChangeKind, DecisionChange, decision_changes
from api.training.run_learning import HeldOutScore, RunLearner
from api.training.trainer import Progress


class Verdict(StrEnum):
    """The gate's answer."""

    ACCEPTED = "accepted"
    REFUSED = "refused"


@dataclass(frozen=True)
class HeldOutComparison:
    """The promoted version and the candidate on one held-out condition."""

    condition: str
    current: HeldOutScore
    candidate: HeldOutScore

    @property
    def problems(self) -> list[str]:
        """Return why the candidate is worse here (empty: at least as good)."""
        out = []
        if self.candidate.accuracy < self.current.accuracy:
            out.append(f"held-out {self.condition}: accuracy {self.candidate.accuracy:.4f} < "
                       f"{self.current.accuracy:.4f} of the promoted version")
        if self.candidate.false_sure > self.current.false_sure:
            out.append(f"held-out {self.condition}: {self.candidate.false_sure} confident wrong answers "
                       f"that would let the robot act, the promoted version {self.current.false_sure}")
        return out


@dataclass(frozen=True)
class GoldenComparison:
    """One golden record replayed with the promoted version and with the candidate."""

    run: str
    changes: tuple[DecisionChange, ...] = ()
    current_matches_recording: bool = True  # the promoted version re-decides the recorded run
    skipped: str = ""  # why the record was not replayed (the model takes no part in it)
    # how the promoted version's replay differs from the recording, by kind (empty: it does not)
    recording_drift: tuple[DecisionChange, ...] = ()

    @property
    def risky(self) -> list[DecisionChange]:
        """Return the changes that open the way to a removal."""
        return [c for c in self.changes if c.risky]

    def summary(self) -> str:
        """Return one line: same, or how many decisions of which kind changed."""
        if self.skipped:
            return f"{self.run}: not replayed ({self.skipped})"
        stale = self._stale()
        if not self.changes:
            return f"{self.run}: same decisions{stale}"
        return f"{self.run}: {_kinds(self.changes)} change(s), {len(self.risky)} risky{stale}"

    def _stale(self) -> str:
        """Return how the promoted version re-decides the recording, where it does not match it."""
        if self.current_matches_recording:
            return ""
        if all(c.kind is ChangeKind.CONFIDENCE for c in self.recording_drift):
            return "; the promoted version re-decides the recording with other confidences only"
        drift = _kinds(self.recording_drift)
        return f"; the promoted version re-decides the recording with {drift} change(s)"


def _kinds(changes: Sequence[DecisionChange]) -> str:
    """Return e.g. ``"2 confidence, 1 action"``."""
    counts = {k: sum(c.kind is k for c in changes) for k in ChangeKind}
    return ", ".join(f"{n} {k.value}" for k, n in counts.items() if n)


@dataclass(frozen=True)
class PromotionReport:
    """What the gate compared and decided."""

    model: str
    candidate: str
    current: str
    verdict: Verdict
    reasons: tuple[str, ...]
    held_out: tuple[HeldOutComparison, ...] = ()
    golden: tuple[GoldenComparison, ...] = field(default_factory=tuple)

    @property
    def accepted(self) -> bool:
        """Return whether the candidate may be promoted."""
        return self.verdict is Verdict.ACCEPTED

    def render(self) -> str:
        """Return the report as lines a person reads."""
        lines = [f"promotion of {self.model} {self.candidate} over {self.current}: {self.verdict.value}"]
        lines += [f"  because {r}" for r in self.reasons]
        lines.append("  held-out (promoted → candidate):")
        for h in self.held_out:
            was, now = h.current, h.candidate
            lines.append(f"    {h.condition}: accuracy {was.accuracy:.4f} → {now.accuracy:.4f}, ECE "
                         f"{was.ece:.4f} → {now.ece:.4f}, confident wrong {was.false_sure} → "
                         f"{now.false_sure} (n={now.samples})")
        lines.append("  golden decision replays (promoted → candidate):")
        for g in self.golden:
            lines.append(f"    {g.summary()}")
            lines += [f"      {c.render()}" for c in g.changes if c.kind is not ChangeKind.CONFIDENCE]
        return "\n".join(lines)

    def to_json(self) -> dict[str, Any]:
        """Return the report as JSON-ready data."""
        return {
            "model": self.model, "candidate": self.candidate, "current": self.current,
            "verdict": self.verdict.value, "reasons": list(self.reasons),
            "held_out": [{"condition": h.condition, "current": asdict(h.current),
                          "candidate": asdict(h.candidate)} for h in self.held_out],
            "golden": [{"run": g.run, "summary": g.summary(), "skipped": g.skipped,
                        "current_matches_recording": g.current_matches_recording,
                        "changes": [{**asdict(c), "kind": c.kind.value} for c in g.changes]}
                       for g in self.golden],
        }


def compare_held_out(learner: RunLearner[Any], current: Path, candidate: Path,
                     held_out: Mapping[str, Sequence[Any]]) -> tuple[HeldOutComparison, ...]:
    """Score the promoted version and the candidate on every held-out condition."""
    return tuple(
        HeldOutComparison(condition, learner.score(current, samples), learner.score(candidate, samples))
        for condition, samples in held_out.items()
    )


def compare_golden(learner: RunLearner[Any], current: Path, candidate: Path, weights_dir: Path,
                   golden: Sequence[Path], progress: Progress) -> tuple[GoldenComparison, ...]:
    """Replay every golden record with the promoted version and with the candidate; compare decisions."""
    replayer = DecisionReplayer()
    before = learner.grounder(current, weights_dir)
    after = learner.grounder(candidate, weights_dir)
    out = []
    for path in golden:
        trace, record = read_golden(path)
        name = path.name.removesuffix(".json")
        if record.header.get("grounding") != "neural":
            mode = record.header.get("grounding")
            out.append(GoldenComparison(name, skipped=f"recorded on the {mode} groundings"))
            continue
        reference = replayer.replay(trace, record, grounder=before)
        replayed = replayer.replay(trace, record, grounder=after)
        changes = decision_changes(name, reference.trace, replayed.trace)
        drift = () if reference.same else tuple(decision_changes(name, trace, reference.trace))
        out.append(GoldenComparison(name, tuple(changes), reference.same, recording_drift=drift))
    progress(f"golden: {len(out)} records replayed with both versions")
    return tuple(out)


def gate(model: str, candidate: str, current: str, held_out: tuple[HeldOutComparison, ...],
         golden: tuple[GoldenComparison, ...]) -> PromotionReport:
    """Return the gate's verdict on the comparisons, with every reason."""
    problems = [p for h in held_out for p in h.problems]
    problems += [f"golden {c.render()}" for g in golden for c in g.risky]
    if not held_out:
        problems.append("no held-out set was scored")
    if problems:
        return PromotionReport(model, candidate, current, Verdict.REFUSED, tuple(problems), held_out, golden)
    changed = sum(bool(g.changes) for g in golden)
    why = (f"at least as good on every held-out condition ({', '.join(h.condition for h in held_out)}) and "
           f"no risky decision in {len(golden)} golden replays ({changed} with changed decisions)")
    return PromotionReport(model, candidate, current, Verdict.ACCEPTED, (why,), held_out, golden)

"""Which decisions of a replayed run a candidate model changes, and which of them could remove falsely.

Two decision replays of one record (docs/replay.md) are compared step by step: the current
model's and the candidate's. Every fact is three-valued as the planner sees it: true and known,
false (or not grounded), or unknown (below its threshold: sensing gets planned). A change of
confidence alone changes no plan; a change of the three-valued state may; a different
dispatched action or fastener end is a different run. A change is *risky* when it opens the way
to a removal (or an approach) the current model did not open: a removal precondition
(:data:`REMOVAL_FACTS`) or a clear head (:data:`APPROACH_FACTS`) newly true and known, a fault no
longer known, an action that commits to removing (:data:`COMMITTING`) where the current model did
something else, or a fastener ending removed that did not. Only the bin sensor makes a fastener
removed (docs/architecture.md, The loop), so a decision replay cannot remove anything itself:
what it can show is the decision that would.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from planner.trace import FactBelief, Trace, TraceStep

REMOVAL_FACTS = frozenset({"clamped", "secured", "grasped", "unfastened", "removed"})
APPROACH_FACTS = frozenset({"target-clear"})  # a head falsely clear sends the tool into a cable
FAULT_FACTS = frozenset({"needs-person"})
COMMITTING = frozenset({"unfasten", "deposit"})
TRUE, FALSE, UNKNOWN = "true", "false", "unknown"


class ChangeKind(StrEnum):
    """What a candidate changed in one step."""

    CONFIDENCE = "confidence"  # same three-valued state, other confidence or class probabilities
    BELIEF = "belief"  # the three-valued state of a fact
    ACTION = "action"  # the dispatched action
    END = "end"  # a fastener's end, or the number of steps


@dataclass(frozen=True)
class DecisionChange:
    """One changed decision of one replayed run."""

    run: str
    step: int
    kind: ChangeKind
    subject: str  # the fact, "action", or the fastener
    current: str
    candidate: str
    risky: bool = False
    why: str = ""

    def render(self) -> str:
        """Return the change as one line a person reads."""
        text = f"{self.run} step {self.step}: {self.subject}: {self.current} → {self.candidate}"
        return text + (f" ({self.why})" if self.why else "")


def three_valued(belief: FactBelief | None) -> str:
    """Return true, false or unknown as the planner sees the belief (not grounded is false)."""
    if belief is None:
        return FALSE
    if not belief.known:
        return UNKNOWN
    return TRUE if belief.value else FALSE


def _described(belief: FactBelief | None) -> str:
    if belief is None:
        return "false"
    said = ", ".join(f"{k} {p:.3f}" for k, p in belief.probabilities.items())
    text = f"{three_valued(belief)} at {belief.confidence:.4f}"
    return text + (f" by {belief.source} ({said})" if belief.source else "")


def _belief_change(run: str, step: int, fact: str, old: FactBelief | None,
                   new: FactBelief | None) -> DecisionChange | None:
    before, after = three_valued(old), three_valued(new)
    if before == after:
        if old is not None and new is not None and (old.confidence, old.probabilities) == (
            new.confidence, new.probabilities
        ):
            return None
        return DecisionChange(run, step, ChangeKind.CONFIDENCE, fact, _described(old), _described(new))
    predicate = fact.strip("()").split()[0]
    why, risky = "", False
    if after == TRUE and predicate in REMOVAL_FACTS:
        why, risky = "sure of a removal precondition the current model was not sure of", True
    elif after == TRUE and predicate in APPROACH_FACTS:
        why, risky = "sure the head is clear where the current model was not: the tool goes in", True
    elif before == TRUE and predicate in FAULT_FACTS:
        why, risky = "no longer sure the fastener needs a person", True
    elif before == TRUE and after == UNKNOWN:
        why = "unsure now: more sensing, no removal"
    return DecisionChange(run, step, ChangeKind.BELIEF, fact, _described(old), _described(new), risky, why)


def step_changes(run: str, current: TraceStep, candidate: TraceStep) -> list[DecisionChange]:
    """Return the facts and the action one step decides differently."""
    before = {b.fact: b for b in current.state}
    after = {b.fact: b for b in candidate.state}
    changes = [
        change
        for fact in sorted(before.keys() | after.keys())
        if (change := _belief_change(run, current.index, fact, before.get(fact), after.get(fact))) is not None
    ]
    if current.action != candidate.action:
        name = (candidate.action or "").strip("()").split(" ")[0]
        risky = name in COMMITTING
        why = "commits to removing where the current model did not" if risky else ""
        changes.append(DecisionChange(run, current.index, ChangeKind.ACTION, "action", str(current.action),
                                      str(candidate.action), risky, why))
    return changes


def decision_changes(run: str, current: Trace, candidate: Trace) -> list[DecisionChange]:
    """Return every decision ``candidate`` makes differently from ``current`` (the same record replayed)."""
    changes: list[DecisionChange] = []
    for old, new in zip(current.steps, candidate.steps, strict=False):
        changes.extend(step_changes(run, old, new))
        if old.action != new.action:
            return changes  # the replay ends at a different action: nothing later is comparable
    if len(current.steps) != len(candidate.steps):
        step = min(len(current.steps), len(candidate.steps))
        changes.append(DecisionChange(run, step, ChangeKind.END, "steps", str(len(current.steps)),
                                      str(len(candidate.steps))))
    ends = {f.id: f.outcome.value for f in current.fasteners}
    for result in candidate.fasteners:
        before = ends.get(result.id, "pending")
        if before != result.outcome.value:
            risky = result.outcome.value == "removed"
            why = "ends removed where the current model did not remove it" if risky else ""
            changes.append(DecisionChange(run, len(candidate.steps), ChangeKind.END, result.id, before,
                                          result.outcome.value, risky, why))
    return changes

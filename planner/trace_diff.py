"""The first decision in which two traces of the same run differ, told so that a person sees why.

Decision replay (docs/replay.md) compares a recorded trace with the trace the current
groundings and planner make from the same recorded outcomes. Per step, in this order: the
grounded state (each fact's value, whether it was known, its confidence and which grounding
decided it), the plan, the dispatched action, its outcome, the replan cause and the effect
mismatches; then the number of steps and each fastener's end. Timings (plan and dispatch
milliseconds, solver calls, cache hits) are not decisions and are not compared.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

from planner.trace import FactBelief, Trace, TraceStep

_COMPARED = (
    ("plan", "plan"),
    ("action", "dispatched action"),
    ("outcome", "outcome"),
    ("outcome_reason", "outcome reason"),
    ("replan_cause", "replan cause"),
    ("mismatches", "effect mismatches"),
)


@dataclass(frozen=True)
class FactFlip:
    """A fact the two groundings of one step saw differently."""

    fact: str
    recorded: FactBelief | None  # None: not grounded (known false)
    replayed: FactBelief | None


@dataclass(frozen=True)
class Divergence:
    """Where and how a replayed trace first differs from the recorded one."""

    step: int
    what: str  # "grounded state", "plan", "dispatched action", …, "steps", "fastener outcome"
    recorded: str
    replayed: str
    flips: tuple[FactFlip, ...] = ()
    recorded_plan: tuple[str, ...] = ()
    replayed_plan: tuple[str, ...] = ()
    recorded_thresholds: Mapping[str, float] | None = None
    replayed_thresholds: Mapping[str, float] | None = None

    def render(self) -> str:
        """Return the divergence as lines a person reads: step, what, both sides, flipped facts."""
        lines = [f"first divergence at step {self.step}: {self.what}"]
        if self.recorded or self.replayed:
            lines += [f"  recorded: {self.recorded}", f"  replayed: {self.replayed}"]
        if self.flips:
            lines.append("  facts grounded differently (recorded → replayed):")
            lines += [f"    {self._flip(f)}" for f in self.flips]
        if self.recorded_plan or self.replayed_plan:
            lines.append(f"  recorded plan: {' '.join(self.recorded_plan[:6]) or '(none)'}")
            lines.append(f"  replayed plan: {' '.join(self.replayed_plan[:6]) or '(none)'}")
        return "\n".join(lines)

    def _flip(self, flip: FactFlip) -> str:
        predicate = flip.fact.strip("()").split()[0]
        text = f"{flip.fact}: {_belief(flip.recorded)} → {_belief(flip.replayed)}"
        before = (self.recorded_thresholds or {}).get(predicate)
        after = (self.replayed_thresholds or {}).get(predicate)
        if before is not None and after is not None and before != after:
            text += f"; threshold of {predicate} {before:g} → {after:g}"
        elif after is not None:
            text += f"; threshold {after:g}"
        return text


def _belief(belief: FactBelief | None) -> str:
    if belief is None:
        return "false (not grounded)"
    status = "known" if belief.known else ("abstained" if belief.source else "unknown")
    text = f"{'true' if belief.value else 'false'} {status} at {belief.confidence:.4f}"
    if belief.source:
        text += f" by {belief.source}"
    if belief.probabilities:
        text += " (" + ", ".join(f"{k} {p:.3f}" for k, p in belief.probabilities.items()) + ")"
    return text


def _state_key(belief: FactBelief) -> tuple[object, ...]:
    return (belief.value, belief.known, belief.confidence, belief.source, tuple(belief.probabilities.items()))


def _flips(recorded: TraceStep, replayed: TraceStep) -> tuple[FactFlip, ...]:
    before = {b.fact: b for b in recorded.state}
    after = {b.fact: b for b in replayed.state}
    flips = []
    for fact in sorted(before.keys() | after.keys()):
        old, new = before.get(fact), after.get(fact)
        if old is None or new is None or _state_key(old) != _state_key(new):
            flips.append(FactFlip(fact, old, new))
    return tuple(flips)


def step_divergence(
    recorded: TraceStep,
    replayed: TraceStep,
    thresholds: tuple[Mapping[str, float] | None, Mapping[str, float] | None] = (None, None),
) -> Divergence | None:
    """Return how one replayed step differs from its recorded twin, or None if it decides the same."""
    plans = (tuple(recorded.plan), tuple(replayed.plan))
    flips = _flips(recorded, replayed)
    if flips:
        return Divergence(
            recorded.index, "grounded state", "", "", flips, *plans, thresholds[0], thresholds[1]
        )
    for attribute, what in _COMPARED:
        old, new = getattr(recorded, attribute), getattr(replayed, attribute)
        if old != new:
            return Divergence(recorded.index, what, repr(old), repr(new), (), *plans, *thresholds)
    return None


def first_divergence(
    recorded: Trace,
    replayed: Trace,
    thresholds: tuple[Mapping[str, float] | None, Mapping[str, float] | None] = (None, None),
) -> Divergence | None:
    """Return the first decision in which ``replayed`` differs from ``recorded``, or None."""
    pairs = list(zip(recorded.steps, replayed.steps, strict=False))
    for k, (old, new) in enumerate(pairs):
        found = step_divergence(old, new, thresholds)
        if found is not None and found.what == "effect mismatches" and k + 1 < len(pairs):
            # the re-grounding after the action is the next step's state: say which facts changed
            return replace(found, flips=_flips(*pairs[k + 1]))
        if found is not None:
            return found
    if len(recorded.steps) != len(replayed.steps):
        step = min(len(recorded.steps), len(replayed.steps))
        return Divergence(
            step, "steps", f"{len(recorded.steps)} steps", f"{len(replayed.steps)} steps"
        )
    ends = {r.id: (r.outcome.value, r.reason) for r in recorded.fasteners}
    for result in replayed.fasteners:
        if ends.get(result.id) != (result.outcome.value, result.reason):
            return Divergence(
                len(recorded.steps), f"fastener outcome of {result.id}", repr(ends.get(result.id)),
                repr((result.outcome.value, result.reason)),
            )
    return None

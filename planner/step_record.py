"""What a trace step says of a state and an action: beliefs, why, expected vs observed."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from domain.ground_action import GroundAction
from domain.state import Fact, State
from planner.strips_model import GroundEffects, StripsModel
from planner.trace import EffectCheck, FactBelief, PreconditionSeen, Why


def fact_beliefs(state: State) -> list[FactBelief]:
    """Return the grounded facts of a state with their confidences, sorted."""
    return [
        FactBelief(
            fact=str(f),
            value=b.value,
            confidence=round(b.confidence, 4),
            known=state.is_known(f),
            source=b.source,
            probabilities=dict(b.probabilities),
        )
        for f, b in sorted(state.beliefs.items())
    ]


def effect_checks(effects: GroundEffects, observed: State) -> list[EffectCheck]:
    """Compare an action's PDDL effects with the re-grounded state."""
    checks = [
        EffectCheck(fact=str(f), expected=True, observed=observed.holds(f), confidence=observed.confidence(f))
        for f in sorted(effects.add)
    ]
    checks += [
        EffectCheck(
            fact=str(f), expected=False, observed=observed.holds(f), confidence=observed.confidence(f)
        )
        for f in sorted(effects.delete - effects.add)
    ]
    return checks


def why_of(
    model: StripsModel, action: GroundAction, state: State, goal: Iterable[Fact], sensed_by: Mapping[str, str]
) -> Why:
    """Explain the chosen action: its preconditions as seen and the goal facts it serves."""
    effects = model.effects(action)
    seen = [
        PreconditionSeen(fact=str(f), required=True, held=state.holds(f), confidence=state.confidence(f))
        for f in sorted(effects.pre_pos)
    ]
    seen += [
        PreconditionSeen(fact=str(f), required=False, held=state.holds(f), confidence=state.confidence(f))
        for f in sorted(effects.pre_neg)
    ]
    serves = sorted(str(g) for g in goal if set(g.args) & set(action.args))
    unknown = sorted(str(f) for f in state.unknown_facts() if set(f.args) & set(action.args))
    summary = f"{action} serves {', '.join(serves) or 'the tool for the next fastener'}"
    if unknown and action.name in set(sensed_by.values()) | {"locate", "probe", "explore"}:
        summary += f"; senses {', '.join(unknown)} (below threshold)"
    return Why(preconditions=seen, serves=serves, summary=summary)

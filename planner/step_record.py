"""What a trace step says of a state and an action: beliefs, why, expected vs observed."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

from domain.ground_action import GroundAction
from domain.state import Fact, State
from planner.problem_builder import initial_facts
from planner.strips_model import GroundEffects, StripsModel
from planner.tool_groups import tool_groups
from planner.trace import EffectCheck, FactBelief, PreconditionSeen, TraceStep, Why

#: the domain's sensing actions: their effects are what they will have found out (optimistic), not
#: changes they make to the world
SENSING_ACTIONS = frozenset({"locate", "probe", "explore"})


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
            disagreement=b.disagreement,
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
    model: StripsModel,
    action: GroundAction,
    state: State,
    goal: Iterable[Fact],
    sensed_by: Mapping[str, str],
    plan: Sequence[GroundAction] = (),
    history: Sequence[TraceStep] = (),
    facts: frozenset[Fact] | None = None,
    tested_by: Mapping[str, str] | None = None,
) -> Why:
    """Explain the chosen action (``plan[0]`` when a plan is given) from the plan's causal links.

    The goal fact it serves and the chain of later actions it serves it through; which of its
    preconditions earlier steps of ``history`` achieved and which a grounding sensed (with what
    confidence); why its fastener comes now; and for a sensing action, or one that tests an
    unknown fact by acting (``tested_by``), the unknown facts it is for. ``facts`` are the facts
    the plan started from (default: the state's, sensed as ``sensed_by`` says).
    """
    effects = model.effects(action)
    seen = [
        PreconditionSeen(fact=str(f), required=True, held=state.holds(f), confidence=state.confidence(f))
        for f in sorted(effects.pre_pos)
    ]
    seen += [
        PreconditionSeen(fact=str(f), required=False, held=state.holds(f), confidence=state.confidence(f))
        for f in sorted(effects.pre_neg)
    ]
    goals = list(goal)
    serves = sorted(str(g) for g in goals if set(g.args) & set(action.args))
    start = initial_facts(state, sensed_by) if facts is None else facts
    chain = causal_chain(model, list(plan) or [action], start, goals)
    unknown = sorted(f for f in state.unknown_facts() if set(f.args) & set(action.args))
    tests = set((tested_by or {}).values())
    sensing = action.name in set(sensed_by.values()) | SENSING_ACTIONS | tests
    needed = [belief_text(state, f) for f in unknown] if sensing else []
    summary = f"{action} serves {', '.join(serves) or 'the tool for the next fastener'}"
    if len(chain) > 1:
        summary += f" through {' → '.join(chain[1:])}"
    if needed:
        verb = "tests" if action.name in tests else "senses"
        summary += f"; {verb} {', '.join(str(f) for f in unknown)} (below threshold)"
    return Why(
        preconditions=seen,
        serves=serves,
        summary=summary,
        chain=chain,
        achieved_by=_achieved_by(effects.pre_pos, history),
        sensed=[belief_text(state, f) for f in sorted(effects.pre_pos) if _grounded(state, f)],
        order=order_reason(state, action),
        needed=needed,
    )


def _grounded(state: State, fact: Fact) -> bool:
    """Return whether a model or rule (not a plain reading) decided the fact."""
    belief = state.beliefs.get(fact)
    return belief is not None and bool(belief.source)


def causal_chain(
    model: StripsModel, plan: Sequence[GroundAction], facts: frozenset[Fact], goal: Iterable[Fact]
) -> list[str]:
    """Return the first action and the later ones it serves a goal fact through, by causal links.

    Walking the plan from ``facts``, a later action is linked when it needs a fact that an action
    already on the chain added and nothing re-made in between; the chain ends at the action that
    achieves a goal fact.
    """
    goals = set(goal)
    chain = [plan[0]]
    supplied: set[Fact] = set()
    current = facts
    for k, step in enumerate(plan):
        effects = model.effects(step)
        if k > 0 and effects.pre_pos & supplied:
            chain.append(step)
        if step is chain[-1]:
            supplied |= effects.add - current
            if effects.add & goals:
                break
        else:
            supplied -= effects.add  # a fact re-made by an action off the chain is not its link
        current = effects.apply(current)
    return [str(a) for a in chain]


def order_reason(state: State, action: GroundAction) -> str:
    """Return why the action's fastener is the one planned now (the pack planner's ordering rule)."""
    fastener = next((a for a in reversed(action.args) if a in state.fasteners), None)
    if fastener is None:
        return "a tool action: it serves the fasteners that follow"
    slot = next((s for s in tool_groups(state.true_facts(), state.fasteners) if s.fastener == fastener), None)
    return slot.reason if slot is not None else f"{fastener} is next in drawing order"


def _achieved_by(needs: Iterable[Fact], history: Sequence[TraceStep]) -> dict[str, int]:
    """Return, per precondition, the latest earlier step whose effect made it true (as observed)."""
    found: dict[str, int] = {}
    wanted = {str(f) for f in needs}
    for step in reversed(history):
        for check in step.expected:
            if check.fact in wanted and check.fact not in found and check.expected and check.observed:
                found[check.fact] = step.index
    return dict(sorted(found.items()))


def belief_text(state: State, fact: Fact) -> str:
    """Return a fact as a grounding left it: value, known or not, confidence and by whom."""
    belief = state.beliefs.get(fact)
    if belief is None:
        return f"{fact} false"
    status = "known" if state.is_known(fact) else ("abstained" if belief.source else "unknown")
    text = f"{fact} {'true' if belief.value else 'false'} {status} at {belief.confidence:.2f}"
    return text + (f" by {belief.source}" if belief.source else "")

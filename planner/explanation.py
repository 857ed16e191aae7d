"""Why each action of a plan is there: its preconditions as seen, and the goal facts it serves.

The plan is walked with unified-planning's sequential simulator (:func:`explain_plan`, any
problem it reads) or, for the disassembly domain's STRIPS actions, with the set-based
:class:`~planner.strips_model.StripsModel` (:func:`explain_strips`, same answer, microseconds
per step, for the service's plan requests). For each step the grounded
preconditions are evaluated in the state the action is applied to; the goal facts it *achieves*
are those false before and true after it; the goal facts it *serves* are those it achieves plus
those served by any later action whose precondition it made true (a causal link).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import lru_cache

import unified_planning.model as up_model
from unified_planning.model import FNode
from unified_planning.model.walkers import StateEvaluator
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import SequentialSimulator

from domain.ground_action import GroundAction
from domain.state import Fact
from planner.strips_model import StripsModel


@dataclass(frozen=True)
class ConditionCheck:
    """One grounded precondition and whether it held in the state the action was applied to."""

    condition: str
    holds: bool


@dataclass(frozen=True)
class ActionExplanation:
    """One plan step: what it needed, what goal facts it achieves and which it serves."""

    index: int
    action: str
    preconditions: tuple[ConditionCheck, ...]
    achieves: tuple[str, ...]
    serves: tuple[str, ...]

    @property
    def applicable(self) -> bool:
        """Return whether every precondition held."""
        return all(c.holds for c in self.preconditions)


@dataclass(frozen=True)
class PlanExplanation:
    """The explanation of every step, in plan order, and whether the goals hold at the end."""

    goals: tuple[str, ...]
    steps: tuple[ActionExplanation, ...]
    goals_reached: bool


@dataclass(frozen=True)
class _Walked:
    """A step as simulated: its grounded precondition conjuncts, the states around it, what changed."""

    instance: ActionInstance
    conditions: tuple[FNode, ...]
    before: up_model.State
    after: up_model.State | None
    changed: frozenset[FNode]


class _Walker:
    """Simulates a plan and answers which step last changed an atom."""

    def __init__(self, problem: up_model.Problem) -> None:
        self.problem = problem
        self.evaluator = StateEvaluator(problem)
        self.atoms_of = problem.environment.free_vars_extractor.get

    def holds(self, expression: FNode, state: up_model.State) -> bool:
        """Return whether ``expression`` is true in ``state``."""
        return bool(self.evaluator.evaluate(expression, state).is_true())

    def walk(self, instances: Sequence[ActionInstance]) -> tuple[up_model.State, list[_Walked]]:
        """Simulate the plan from the initial state, stopping after the first inapplicable step."""
        substituter = self.problem.environment.substituter
        manager = self.problem.environment.expression_manager
        walked: list[_Walked] = []
        with SequentialSimulator(self.problem) as simulator:
            initial = simulator.get_initial_state()
            state: up_model.State | None = initial
            for instance in instances:
                if state is None:
                    break
                action = instance.action
                binding = {
                    manager.ParameterExp(p): a
                    for p, a in zip(action.parameters, instance.actual_parameters, strict=True)
                }
                preconditions = (
                    action.preconditions if isinstance(action, up_model.InstantaneousAction) else []
                )
                grounded = tuple(substituter.substitute(c, binding) for c in conjuncts(preconditions))
                after = simulator.apply(state, instance)
                changed = self._changed(action, binding, state, after)
                walked.append(_Walked(instance, grounded, state, after, changed))
                state = after
        return initial, walked

    def _changed(
        self,
        action: up_model.Action,
        binding: dict[FNode, FNode],
        before: up_model.State,
        after: up_model.State | None,
    ) -> frozenset[FNode]:
        """Return the ground atoms whose value differs after the step."""
        if after is None or not isinstance(action, up_model.InstantaneousAction):
            return frozenset()
        substituter = self.problem.environment.substituter
        atoms = {substituter.substitute(e.fluent, binding) for e in action.effects if not e.forall}
        return frozenset(a for a in atoms if a.is_fluent_exp() and before.get_value(a) != after.get_value(a))

    def supporter(self, walked: Sequence[_Walked], j: int, condition: FNode) -> int | None:
        """Return the last step before ``j`` that changed an atom of ``condition``, if any."""
        atoms = self.atoms_of(condition)
        return next((i for i in range(j - 1, -1, -1) if walked[i].changed & atoms), None)


def explain_plan(problem: up_model.Problem, plan: SequentialPlan) -> PlanExplanation:
    """Explain each action of ``plan`` on ``problem``; stop at the first inapplicable one."""
    walker = _Walker(problem)
    goals = tuple(conjuncts(problem.goals))
    initial, walked = walker.walk(plan.actions)
    final = walked[-1].after if walked else initial
    reached = final is not None and all(walker.holds(g, final) for g in goals)
    achieves = [_achieved(walker, goals, w) for w in walked]
    serves = _serves(walker, initial, walked, achieves)
    steps = tuple(
        ActionExplanation(
            index=i,
            action=action_text(w.instance),
            preconditions=tuple(
                ConditionCheck(fact_text(c), walker.holds(c, w.before)) for c in w.conditions
            ),
            achieves=tuple(fact_text(g) for g in achieves[i]),
            serves=tuple(fact_text(g) for g in goals if g in serves[i]),
        )
        for i, w in enumerate(walked)
    )
    return PlanExplanation(goals=tuple(fact_text(g) for g in goals), steps=steps, goals_reached=reached)


def conjuncts(expressions: Iterable[FNode]) -> list[FNode]:
    """Flatten nested ``and`` into its conjuncts."""
    out: list[FNode] = []
    for expression in expressions:
        out.extend(conjuncts(expression.args) if expression.is_and() else [expression])
    return out


def fact_text(expression: FNode) -> str:
    """Render a ground expression PDDL-style: ``(located s1)``, ``(not (mounted gripper))``."""
    if expression.is_fluent_exp():
        return "(" + " ".join([expression.fluent().name, *(str(a) for a in expression.args)]) + ")"
    if expression.is_not():
        return f"(not {fact_text(expression.arg(0))})"
    return str(expression)


def action_text(instance: ActionInstance) -> str:
    """Render an action instance PDDL-style: ``(mate s1)``."""
    return "(" + " ".join([instance.action.name, *(str(p) for p in instance.actual_parameters)]) + ")"


def _achieved(walker: _Walker, goals: Sequence[FNode], step: _Walked) -> list[FNode]:
    """Return the goal facts false before the step and true after it."""
    after = step.after
    if after is None:
        return []
    touched = [g for g in goals if walker.atoms_of(g) & step.changed]
    return [g for g in touched if not walker.holds(g, step.before) and walker.holds(g, after)]


def _serves(
    walker: _Walker, initial: up_model.State, walked: Sequence[_Walked], achieves: Sequence[list[FNode]]
) -> list[set[FNode]]:
    """Propagate served goals backwards along causal links that establish a precondition.

    A precondition the initial state already satisfied is restored, not established, by the step
    that last changed it: counting those links would make tool bookkeeping serve every goal.
    """
    serves = [set(a) for a in achieves]
    for j in range(len(walked) - 1, -1, -1):
        if not serves[j]:
            continue
        for condition in walked[j].conditions:
            if walker.holds(condition, initial):
                continue
            supporter = walker.supporter(walked, j, condition)
            if supporter is not None:
                serves[supporter] |= serves[j]
    return serves


def explain_strips(
    model: StripsModel, facts: frozenset[Fact], plan: Sequence[GroundAction], goal: Sequence[Fact]
) -> PlanExplanation:
    """Explain a STRIPS plan from the true ``facts``, by the rules of :func:`explain_plan`.

    One mutable set walks the plan, and each step records only what it changed: the cost is the
    plan's effects, not a copy of the whole state per step.
    """
    current = set(facts)
    goals = frozenset(goal)
    effects = []
    changed: list[frozenset[Fact]] = []
    achieves: list[list[Fact]] = []
    failed: frozenset[Fact] | None = None  # the state before an inapplicable step
    last_change: dict[Fact, int] = {}  # the latest step so far that changed each atom
    supporters: list[set[int]] = []  # per step: the steps that established its preconditions
    for index, action in enumerate(plan):
        eff = model.effects(action)
        effects.append(eff)
        if not (eff.pre_pos <= current and current.isdisjoint(eff.pre_neg)):
            failed = frozenset(current)
            achieves.append([])
            break
        # a precondition the initial state did not satisfy was established by its last changer
        established = (eff.pre_pos - facts) | (eff.pre_neg & facts)
        supporters.append({last_change[a] for a in established if a in last_change})
        # what a step changed, from its (small) effect sets rather than by comparing whole states
        step_changed = (eff.add - current) | ((eff.delete - eff.add) & current)
        current.difference_update(eff.delete)
        current.update(eff.add)
        changed.append(step_changed)
        for atom in step_changed:
            last_change[atom] = index
        hit = step_changed & goals
        achieves.append([g for g in goal if g in hit and g in current] if hit else [])
    steps_done = len(changed)
    serves = [set(a) for a in achieves]
    for j in range(steps_done - 1, -1, -1):
        if serves[j]:
            for supporter in supporters[j]:
                serves[supporter] |= serves[j]
    text = {g: str(g) for g in goal}
    served: dict[frozenset[Fact], tuple[str, ...]] = {}  # steps of one fastener serve the same goals

    def served_text(goals_served: set[Fact]) -> tuple[str, ...]:
        key = frozenset(goals_served)
        if key not in served:
            served[key] = tuple(text[g] for g in goal if g in key)
        return served[key]

    steps = tuple(
        ActionExplanation(
            index=i,
            action=str(plan[i]),
            # an applied step's preconditions all held (that is what applicable means)
            preconditions=(
                _all_held(eff.pre_pos, eff.pre_neg)
                if failed is None or i < steps_done
                else _strips_checks(eff.pre_pos, eff.pre_neg, failed)
            ),
            achieves=tuple(text[g] for g in achieves[i]),
            serves=served_text(serves[i]),
        )
        for i, eff in enumerate(effects)
    )
    reached = steps_done == len(plan) and all(g in current for g in goal)
    return PlanExplanation(goals=tuple(text[g] for g in goal), steps=steps, goals_reached=reached)


def _strips_checks(
    positive: frozenset[Fact], negative: frozenset[Fact], facts: frozenset[Fact]
) -> tuple[ConditionCheck, ...]:
    return tuple(
        ConditionCheck(text, (f in facts) == wanted) for text, f, wanted in _rendered(positive, negative)
    )


@lru_cache(maxsize=4096)
def _all_held(positive: frozenset[Fact], negative: frozenset[Fact]) -> tuple[ConditionCheck, ...]:
    """Return the checks of preconditions that all held (memoised: a plan repeats its schemas)."""
    return tuple(ConditionCheck(text, True) for text, _, _ in _rendered(positive, negative))


@lru_cache(maxsize=4096)
def _rendered(positive: frozenset[Fact], negative: frozenset[Fact]) -> tuple[tuple[str, Fact, bool], ...]:
    """Return each precondition's text, fact and wanted truth, sorted (memoised: schemas repeat)."""
    return tuple(
        [(str(f), f, True) for f in sorted(positive)] + [(f"(not {f})", f, False) for f in sorted(negative)]
    )

"""A fast STRIPS view of the domain's action schemas: applicability, effects, simulation.

unified-planning validates every plan template; this set-based model checks the
composition of templates against the full grounded state in microseconds, gives
each step's expected effects, and reports which preconditions held.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from unified_planning.model import FNode, InstantaneousAction, Problem

from domain.errors import PlanValidationError, UnknownNameError, UnsupportedPddlError
from domain.ground_action import GroundAction
from domain.state import Fact

# An atom template: predicate and, per argument, ("param", index) or ("const", name).
Term = tuple[str, int | str]
AtomTemplate = tuple[str, tuple[Term, ...]]
MEMO_LIMIT = 200_000  # ground actions whose effects are kept (a few hundred bytes each)


@dataclass(frozen=True)
class ActionSchema:
    """Preconditions and effects of one PDDL action as atom templates."""

    name: str
    parameters: tuple[str, ...]
    parameter_types: tuple[str, ...]
    pre_pos: tuple[AtomTemplate, ...]
    pre_neg: tuple[AtomTemplate, ...]
    add: tuple[AtomTemplate, ...]
    delete: tuple[AtomTemplate, ...]

    def bind(
        self, templates: Iterable[AtomTemplate], args: Sequence[str], interned: dict[Fact, Fact]
    ) -> frozenset[Fact]:
        """Instantiate atom templates with the action's arguments, one object per distinct fact.

        Sharing one object per fact across actions lets set lookups between effects of
        different steps stop at identity instead of comparing field by field.
        """
        facts = (
            Fact(pred, tuple(args[int(v)] if kind == "param" else str(v) for kind, v in terms))
            for pred, terms in templates
        )
        return frozenset(interned.setdefault(f, f) for f in facts)


@dataclass(frozen=True)
class GroundEffects:
    """What a ground action needs and does."""

    pre_pos: frozenset[Fact]
    pre_neg: frozenset[Fact]
    add: frozenset[Fact]
    delete: frozenset[Fact]

    def applicable(self, facts: frozenset[Fact]) -> bool:
        """Return whether the preconditions hold in ``facts``."""
        return self.pre_pos <= facts and not (self.pre_neg & facts)

    def apply(self, facts: frozenset[Fact]) -> frozenset[Fact]:
        """Return the successor state (delete then add, as in PDDL)."""
        return (facts - self.delete) | self.add


class StripsModel:
    """The domain's actions as set operations over ground facts."""

    def __init__(self, problem: Problem) -> None:
        self.schemas: dict[str, ActionSchema] = {a.name: _schema(a) for a in problem.actions}
        self.predicates: tuple[str, ...] = tuple(f.name for f in problem.fluents)
        self._cache: dict[GroundAction, GroundEffects] = {}
        self._facts: dict[Fact, Fact] = {}

    def effects(self, action: GroundAction) -> GroundEffects:
        """Return the ground preconditions and effects of ``action`` (memoised)."""
        cached = self._cache.get(action)
        if cached is not None:
            return cached
        schema = self.schemas.get(action.name)
        if schema is None:
            raise UnknownNameError("action", action.name, self.schemas)
        if len(action.args) != len(schema.parameters):
            raise PlanValidationError(
                f"{action} takes {len(schema.parameters)} arguments ({', '.join(schema.parameters)})"
            )
        if len(self._cache) >= MEMO_LIMIT:  # a long-lived service meets unboundedly many names
            self._cache.clear()
            self._facts.clear()
        ground = GroundEffects(
            schema.bind(schema.pre_pos, action.args, self._facts),
            schema.bind(schema.pre_neg, action.args, self._facts),
            schema.bind(schema.add, action.args, self._facts),
            schema.bind(schema.delete, action.args, self._facts),
        )
        self._cache[action] = ground
        return ground

    def simulate(self, facts: frozenset[Fact], plan: Sequence[GroundAction]) -> frozenset[Fact]:
        """Apply ``plan`` from ``facts``; raise PlanValidationError at the first inapplicable step.

        One mutable set walks the plan: a step costs its effects, not a copy of the whole state.
        """
        current = set(facts)
        for index, action in enumerate(plan):
            eff = self.effects(action)
            if not (eff.pre_pos <= current and current.isdisjoint(eff.pre_neg)):
                missing = sorted(map(str, eff.pre_pos - current))
                forbidden = sorted(map(str, eff.pre_neg & current))
                raise PlanValidationError(
                    f"step {index} {action} not applicable: missing {missing}, forbidden {forbidden}"
                )
            current.difference_update(eff.delete)
            current.update(eff.add)
        return frozenset(current)

    def check(self, facts: frozenset[Fact], plan: Sequence[GroundAction], goal: Iterable[Fact]) -> None:
        """Raise PlanValidationError unless ``plan`` is applicable and reaches ``goal``."""
        final = self.simulate(facts, plan)
        unmet = sorted(str(g) for g in goal if g not in final)
        if unmet:
            raise PlanValidationError(f"plan ends without goal facts {unmet}")


def _schema(action: InstantaneousAction) -> ActionSchema:
    names = tuple(p.name for p in action.parameters)
    index: Mapping[str, int] = {n: i for i, n in enumerate(names)}
    pos: list[AtomTemplate] = []
    neg: list[AtomTemplate] = []
    for pre in action.preconditions:
        _split_condition(pre, index, pos, neg, action.name)
    add: list[AtomTemplate] = []
    delete: list[AtomTemplate] = []
    for eff in action.effects:
        if eff.is_conditional() or not eff.value.is_bool_constant():
            raise UnsupportedPddlError("conditional-effects", f"action {action.name}: only STRIPS effects")
        (add if eff.value.bool_constant_value() else delete).append(_atom(eff.fluent, index))
    return ActionSchema(
        action.name,
        names,
        tuple(p.type.name for p in action.parameters),  # type: ignore[attr-defined]
        tuple(pos),
        tuple(neg),
        tuple(add),
        tuple(delete),
    )


def _split_condition(
    node: FNode, index: Mapping[str, int], pos: list[AtomTemplate], neg: list[AtomTemplate], name: str
) -> None:
    if node.is_and():
        for arg in node.args:
            _split_condition(arg, index, pos, neg, name)
    elif node.is_not() and node.arg(0).is_fluent_exp():
        neg.append(_atom(node.arg(0), index))
    elif node.is_fluent_exp():
        pos.append(_atom(node, index))
    else:
        raise UnsupportedPddlError("adl", f"action {name}: precondition {node} is not STRIPS")


def _atom(node: FNode, index: Mapping[str, int]) -> AtomTemplate:
    terms: list[Term] = []
    for arg in node.args:
        if arg.is_parameter_exp():
            terms.append(("param", index[arg.parameter().name]))
        else:
            terms.append(("const", arg.object().name))
    return node.fluent().name, tuple(terms)

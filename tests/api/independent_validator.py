"""A plan validator independent of unified-planning: the ``pddl`` package's parser, our own semantics.

Covers classical PDDL with typing, negative and disjunctive conditions, equality, quantifiers,
conditional effects and (ignored) action costs: enough to re-check what the service returns.
Names are compared lower case (PDDL is case-insensitive; the ``pddl`` package keeps case).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from itertools import product
from pathlib import Path

from pddl import parse_domain, parse_problem
from pddl.core import Action, Domain, Problem
from pddl.logic.base import And, ExistsCondition, ForallCondition, Imply, Not, Or
from pddl.logic.effects import Forall, When
from pddl.logic.functions import FunctionExpression
from pddl.logic.predicates import EqualTo, Predicate
from pddl.logic.terms import Constant, Variable

Atom = tuple[str, tuple[str, ...]]
Binding = Mapping[str, str]


class World:
    """Objects with their types (and supertypes) of one domain + problem."""

    def __init__(self, domain: Domain, problem: Problem) -> None:
        parents = {
            str(k).lower(): str(v).lower() if v is not None else "object"
            for k, v in dict(domain.types).items()
        }
        self.objects: dict[str, set[str]] = {}
        for term in [*domain.constants, *problem.objects]:
            kinds = {"object"}
            for tag in term.type_tags or {"object"}:
                kind: str | None = str(tag).lower()
                while kind is not None and kind not in kinds:
                    kinds.add(kind)
                    kind = parents.get(kind)
            self.objects[str(term.name).lower()] = kinds

    def of_type(self, tags: Iterable[object]) -> list[str]:
        """Return the objects of any of ``tags`` (all objects when untyped)."""
        wanted = {str(t).lower() for t in tags} or {"object"}
        return sorted(o for o, kinds in self.objects.items() if kinds & wanted)

    def bindings(self, variables: Iterable[Variable], base: Binding) -> Iterator[dict[str, str]]:
        """Enumerate every typed assignment of ``variables`` on top of ``base``."""
        variables = list(variables)
        pools = [self.of_type(v.type_tags) for v in variables]
        for values in product(*pools):
            yield {**base, **{str(v.name).lower(): val for v, val in zip(variables, values, strict=True)}}


def _name(term: object, binding: Binding) -> str:
    if isinstance(term, Variable):
        return binding[str(term.name).lower()]
    if isinstance(term, Constant):
        return str(term.name).lower()
    raise TypeError(f"unexpected term {term!r}")


def _atom(predicate: Predicate, binding: Binding) -> Atom:
    return str(predicate.name).lower(), tuple(_name(t, binding) for t in predicate.terms)


def holds(formula: object, state: set[Atom], binding: Binding, world: World) -> bool:
    """Evaluate a condition in ``state``."""
    if formula is None:
        return True
    if isinstance(formula, Predicate):
        return _atom(formula, binding) in state
    if isinstance(formula, EqualTo):
        return _name(formula.left, binding) == _name(formula.right, binding)
    if isinstance(formula, Not):
        return not holds(formula.argument, state, binding, world)
    if isinstance(formula, And):
        return all(holds(f, state, binding, world) for f in formula.operands)
    if isinstance(formula, Or):
        return any(holds(f, state, binding, world) for f in formula.operands)
    if isinstance(formula, Imply):
        *premises, conclusion = formula.operands
        return not all(holds(f, state, binding, world) for f in premises) or holds(
            conclusion, state, binding, world
        )
    if isinstance(formula, ForallCondition):
        return all(
            holds(formula.condition, state, b, world) for b in world.bindings(formula.variables, binding)
        )
    if isinstance(formula, ExistsCondition):
        return any(
            holds(formula.condition, state, b, world) for b in world.bindings(formula.variables, binding)
        )
    raise NotImplementedError(f"condition {formula!r}")


def effects(effect: object, state: set[Atom], binding: Binding, world: World) -> tuple[set[Atom], set[Atom]]:
    """Return the atoms an effect adds and deletes, conditions evaluated in the pre-state."""
    adds: set[Atom] = set()
    deletes: set[Atom] = set()
    if (
        effect is None
        or isinstance(effect, FunctionExpression)
        or type(effect).__name__ in ("Increase", "Decrease")
    ):
        return adds, deletes  # action costs do not change truth
    if isinstance(effect, Predicate):
        adds.add(_atom(effect, binding))
    elif isinstance(effect, Not):
        deletes.add(_atom(effect.argument, binding))
    elif isinstance(effect, And):
        for part in effect.operands:
            a, d = effects(part, state, binding, world)
            adds |= a
            deletes |= d
    elif isinstance(effect, When):
        if holds(effect.condition, state, binding, world):
            adds, deletes = effects(effect.effect, state, binding, world)
    elif isinstance(effect, Forall):
        for inner in world.bindings(effect.variables, binding):
            a, d = effects(effect.effect, state, inner, world)
            adds |= a
            deletes |= d
    else:
        raise NotImplementedError(f"effect {effect!r}")
    return adds, deletes


def validate(domain_path: Path, problem_path: Path, plan: list[str]) -> str:
    """Return '' if ``plan`` (steps like ``"(move a b)"``) solves the problem, else why not."""
    domain = parse_domain(domain_path)
    problem = parse_problem(problem_path)
    world = World(domain, problem)
    actions: dict[str, Action] = {str(a.name).lower(): a for a in domain.actions}
    state: set[Atom] = {_atom(p, {}) for p in problem.init if isinstance(p, Predicate)}
    for index, step in enumerate(plan):
        name, *args = step.strip("()").lower().split()
        action = actions.get(name)
        if action is None:
            return f"step {index}: no action {name}"
        parameters = list(action.parameters)
        if len(args) != len(parameters):
            return f"step {index}: {step} has {len(args)} arguments, {name} takes {len(parameters)}"
        for parameter, arg in zip(parameters, args, strict=True):
            if arg not in world.of_type(parameter.type_tags):
                return f"step {index}: {arg} is not of the type of ?{parameter.name}"
        binding = {str(p.name).lower(): a for p, a in zip(parameters, args, strict=True)}
        if not holds(action.precondition, state, binding, world):
            return f"step {index}: {step} is not applicable"
        adds, deletes = effects(action.effect, state, binding, world)
        state = (state - deletes) | adds
    return "" if holds(problem.goal, state, {}, world) else "the goal does not hold at the end"

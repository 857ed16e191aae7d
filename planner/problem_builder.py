"""Build unified-planning problems from a grounded state: the domain is read once.

Unknown facts are closed to false, and the knowledge predicate of their
sensing action is cleared too (``sensed_by``), so the planner plans a sensing
action instead of acting on a guess. Once that sensing action has looked again
without deciding a fact (its knowledge fact is *exhausted*), a further look would
tell no more: the knowledge fact stays, and a fact with an action that tests it by
acting (``tested_by``: push for obstructs; where the groundings cross-validate, the
guarded descent of the socket or the fingers for target-clear) is assumed instead, as a sensing action's
effects are, so that the test gets planned and its outcome re-grounded. Nothing is
assumed of a fact without such a test: without the touch, target-clear stays false, never
clear.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping
from functools import cached_property

from unified_planning.io import PDDLReader
from unified_planning.model import FNode, Object, Problem

import domain
from domain.errors import lookup
from domain.state import Fact, State, unary
from planner.strips_model import StripsModel

#: fastener kinds whose test by acting goes where the grounding leans: a socket's descent onto a
#: screw's head feels all of it, so a head the image thinks clear is felt for before anything is
#: pushed. A nut's fingers feel only where they come down, beside two flats: a named obstacle is
#: pushed off a nut first, whatever the image leans to.
LEANING_TESTS = frozenset({"screw"})


class DomainModel:
    """The parsed disassembly domain, its STRIPS view and a problem factory."""

    def __init__(self, text: str | None = None) -> None:
        self.text = text if text is not None else domain.domain_text()
        self._reader = PDDLReader()
        self.base: Problem = self._reader.parse_problem_string(self.text)

    @cached_property
    def strips(self) -> StripsModel:
        """Return the set-based view of the domain's actions."""
        return StripsModel(self.base)

    @cached_property
    def action_names(self) -> frozenset[str]:
        """Return the names of the domain's actions (what an executor must run)."""
        return frozenset(a.name for a in self.base.actions)

    @cached_property
    def predicate_names(self) -> frozenset[str]:
        """Return the names of the domain's predicates (what the groundings must give)."""
        return frozenset(f.name for f in self.base.fluents)

    @cached_property
    def constants(self) -> frozenset[str]:
        """Return the names of the domain's constants (the tools)."""
        return frozenset(o.name for o in self.base.all_objects)

    def build(
        self,
        facts: Iterable[Fact],
        objects: Mapping[str, str],
        goal: Iterable[Fact],
        name: str = "pack",
    ) -> Problem:
        """Return a problem with ``objects`` (name -> type), true ``facts`` and conjunctive ``goal``."""
        problem = self.base.clone()
        problem.name = name
        for obj, type_name in objects.items():
            problem.add_object(Object(obj, problem.user_type(type_name)))
        fluents = {f.name: f for f in problem.fluents}
        known = {o.name: o for o in problem.all_objects}

        def atom(fact: Fact) -> FNode:
            fluent = lookup(fluents, fact.predicate, "predicate")
            return fluent(*(lookup(known, a, "object") for a in fact.args))

        for fact in facts:
            problem.set_initial_value(atom(fact), True)
        for fact in goal:
            problem.add_goal(atom(fact))
        return problem


def initial_facts(
    state: State,
    sensed_by: Mapping[str, str],
    tested_by: Collection[str] = (),
    exhausted: Collection[Fact] = (),
    tested_on: Mapping[str, Collection[str]] | None = None,
) -> frozenset[Fact]:
    """Return the facts true in the planning problem: known-true facts minus unknown knowledge.

    An unknown fact whose knowledge fact is in ``exhausted`` leaves it true; if its predicate is
    in ``tested_by`` (and, where ``tested_on`` names the fastener kinds its test applies to, the
    fastener is one), the fact itself is assumed true (the module docstring says why). One test is
    planned at a time: of one fastener's facts that could be assumed, those whose grounding leans
    to true go first on a screw (a head the image thinks clear is felt for by the socket, one it
    thinks covered is pushed, :data:`LEANING_TESTS`), and among them the first predicate in
    ``tested_by``'s order.
    """
    true, unknown = state.known_and_unknown()
    sensing: list[Fact] = []
    testable: dict[str, list[Fact]] = {}
    for fact in unknown:
        if (k := sensed_by.get(fact.predicate)) is None:
            continue
        knowledge = unary(k, fact.args[-1])
        if knowledge not in exhausted:
            sensing.append(knowledge)
        elif fact.predicate in tested_by and _applies(state, fact, tested_on):
            testable.setdefault(fact.args[-1], []).append(fact)
    facts = true.difference(sensing) if sensing else true
    if not testable:
        return facts
    rank = {p: k for k, p in enumerate(tested_by)}
    assumed: list[Fact] = []
    for fid, candidates in testable.items():
        lean = state.fasteners.get(fid) in LEANING_TESTS
        leaning = [f for f in candidates if lean and state.beliefs[f].value] or candidates
        first = min(rank[f.predicate] for f in leaning)
        assumed.extend(f for f in leaning if rank[f.predicate] == first)
    return facts.union(assumed)


def _applies(state: State, fact: Fact, tested_on: Mapping[str, Collection[str]] | None) -> bool:
    """Return whether the test of ``fact``'s predicate applies to its fastener's kind."""
    kinds = (tested_on or {}).get(fact.predicate)
    return kinds is None or state.fasteners.get(fact.args[-1]) in kinds


def pack_objects(state: State) -> dict[str, str]:
    """Return the problem objects of a state: fasteners and obstacles with their PDDL types."""
    objects = {fid: "fastener" for fid in state.fasteners}
    objects.update({oid: "obstacle" for oid in state.obstacles})
    return objects


def done_goal(fasteners: Iterable[str]) -> tuple[Fact, ...]:
    """Return the goal that every fastener is done (removed or handed over)."""
    return tuple(Fact("done", (f,)) for f in fasteners)

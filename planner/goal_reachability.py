"""Why a goal is unreachable: the goal facts the delete relaxation cannot reach, and what would help.

The delete relaxation (Bonet & Geffner, "Planning as heuristic search", AIJ 2001; Hoffmann &
Nebel, "The FF planning system", JAIR 2001) ignores delete effects; negative preconditions are
ignored here too, so the facts it reaches include those of every reachable state, and a goal
fact it cannot reach is unreachable in the problem itself.

For those goal facts the analysis looks for facts missing from the state that would make them
reachable. Candidates are the unreached positive preconditions on the chains of achievers back
from the goal facts (breadth first); achievers with a static precondition the state denies
(mating a nut as if it were a screw) are passed over unless nothing else helps. The set of all
candidates is shrunk greedily, keeping only what the relaxation needs: first the static facts
(no action adds or deletes them: fault flags, fastener kinds), then predicate by predicate in
the order the chains met them (nearest the goal first), then fact by fact inside a predicate
that has to stay. What remains are the facts the state has to state itself, e.g. that a tool is
mounted, the hand is empty and the tool is idle. The set left is minimal (each of its facts is
needed), not necessarily the smallest, unless the budget of relaxed fixpoints
(``MAX_CLOSURES``) ran out first.
"""

from __future__ import annotations

import itertools
from collections import defaultdict, deque
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass

from domain.state import Fact
from planner.strips_model import ActionSchema, AtomTemplate, StripsModel

MAX_CANDIDATES = 2000  # facts the backward search may collect
MAX_CLOSURES = 64  # relaxed fixpoints the shrinking may spend
MAX_SINGLES = 16  # a predicate with more candidate facts than this stays whole
Binding = tuple[str | None, ...]
Oracle = Callable[[Iterable[Fact]], bool]  # whether extra facts make the goal facts reachable


@dataclass(frozen=True)
class Unreachable:
    """Goal facts the relaxed problem cannot reach, and missing facts that would make them reachable.

    ``missing`` is empty when no set of facts on the achiever chains helps (an object is missing,
    say); ``hints`` says per predicate of ``missing`` what the state lacks ("no tool is mounted").
    """

    goals: tuple[Fact, ...]
    missing: tuple[Fact, ...]
    hints: tuple[str, ...]

    def sentence(self, shown: int = 5) -> str:
        """Return a one-line reason: which goal facts, what would reach them, what the state lacks."""
        text = f"{_listed(self.goals, shown)} cannot be reached even ignoring delete effects"
        if self.missing:
            text += f"; they would be with {_listed(self.missing, shown)}: {', '.join(self.hints[:shown])}"
        return text


class RelaxedReachability:
    """The delete relaxation of a STRIPS model over typed objects."""

    def __init__(self, model: StripsModel, types: Mapping[str, str]) -> None:
        self.schemas = tuple(model.schemas.values())
        self.types = dict(types)
        self.of_type: dict[str, tuple[str, ...]] = defaultdict(tuple)
        for name, kind in sorted(types.items()):
            self.of_type[kind] += (name,)
        self.static = _static_predicates(self.schemas)
        self.signature = {p: t for s in self.schemas for p, t in _predicate_types(s)}

    def closure(self, facts: Iterable[Fact], closed: frozenset[Fact] = frozenset()) -> frozenset[Fact]:
        """Return every fact the relaxation reaches from ``facts`` and ``closed``.

        ``closed`` is a set the relaxation cannot grow (a closure already), so only action
        instances with a precondition among the other facts are tried: semi-naive evaluation,
        each round matching one precondition against what the round before added.
        """
        reached = set(closed) | set(facts)
        index = _Index(reached)
        delta: set[Fact] | None = (reached - closed) if closed else None  # None: every instance
        while delta is None or delta:
            fresh = None if delta is None else _Index(delta)
            new: set[Fact] = set()
            for schema in self.schemas:
                for binding in self._bindings(schema, index, fresh):
                    new.update(_bound(schema.add, binding))
            delta = new - reached
            reached |= delta
            for fact in delta:
                index.add(fact)
        return frozenset(reached)

    def explain(self, facts: frozenset[Fact], goal: Sequence[Fact]) -> Unreachable | None:
        """Return what the relaxation says about ``goal`` from ``facts``; None if it reaches it all."""
        reached = self.closure(facts)
        lost = tuple(g for g in goal if g not in reached)
        if not lost:
            return None
        budget = [MAX_CLOSURES]

        def helps(extra: Iterable[Fact]) -> bool:
            budget[0] -= 1
            return set(lost) <= self.closure(extra, closed=reached)

        # achievers whose static preconditions hold first (a screw is not mated as a nut), then all
        for respect_static in (True, False):
            candidates = self._candidates(lost, reached, facts if respect_static else None)
            if candidates and helps(candidates):
                kept = self._shrink(candidates, helps, budget)
                return Unreachable(lost, tuple(kept), self._hints(kept, facts))
        return Unreachable(lost, (), ())

    def _bindings(
        self, schema: ActionSchema, index: _Index, fresh: _Index | None
    ) -> Iterator[tuple[str, ...]]:
        """Yield the argument tuples whose positive preconditions hold in ``index``.

        With ``fresh``, only those with at least one precondition in ``fresh``.
        """
        start: Binding = (None,) * len(schema.parameters)

        def size(atom: AtomTemplate) -> int:
            return index.size(atom[0])

        if fresh is None:
            order = sorted(schema.pre_pos, key=size)
            yield from self._match(schema, order, [index] * len(order), start)
            return
        for i, atom in enumerate(schema.pre_pos):
            if fresh.size(atom[0]):
                others = sorted(schema.pre_pos[:i] + schema.pre_pos[i + 1 :], key=size)
                sources = [fresh, *[index] * len(others)]
                yield from self._match(schema, [atom, *others], sources, start)

    def _match(
        self,
        schema: ActionSchema,
        order: Sequence[AtomTemplate],
        sources: Sequence[_Index],
        binding: Binding,
    ) -> Iterator[tuple[str, ...]]:
        """Yield the completions of ``binding`` that match ``order[k]`` against ``sources[k]``."""
        if not order:
            yield from self._filled(schema, binding)
            return
        predicate, terms = order[0]
        for fact in sources[0].matching(predicate, terms, binding):
            extended = self._unify(schema, terms, fact.args, binding)
            if extended is not None:
                yield from self._match(schema, order[1:], sources[1:], extended)

    def _unify(
        self,
        schema: ActionSchema,
        terms: Sequence[tuple[str, int | str]],
        args: Sequence[str],
        binding: Binding,
    ) -> Binding | None:
        """Return ``binding`` extended so that ``terms`` name ``args``, or None if they cannot."""
        if len(terms) != len(args):
            return None
        out = list(binding)
        for (kind, value), arg in zip(terms, args, strict=True):
            if kind == "const":
                if value != arg:
                    return None
                continue
            slot = int(value)
            if out[slot] is None:
                if self.types.get(arg) != schema.parameter_types[slot]:
                    return None
                out[slot] = arg
            elif out[slot] != arg:
                return None
        return tuple(out)

    def _filled(self, schema: ActionSchema, binding: Binding) -> Iterator[tuple[str, ...]]:
        """Yield ``binding`` with its free parameters set to every object of their type."""
        choices = [
            (arg,) if arg is not None else self.of_type.get(schema.parameter_types[i], ())
            for i, arg in enumerate(binding)
        ]
        for args in itertools.product(*choices):
            yield tuple(args)

    def _candidates(
        self, lost: Sequence[Fact], reached: frozenset[Fact], facts: frozenset[Fact] | None
    ) -> list[Fact]:
        """Return unreached preconditions on the achiever chains back from ``lost``, nearest first.

        Given ``facts``, achievers with a static precondition false in them are passed over.
        """
        seen = set(lost)
        queue = deque(lost)
        found: list[Fact] = []
        while queue and len(found) < MAX_CANDIDATES:
            wanted = queue.popleft()
            for schema, args in self._achievers(wanted):
                needs = sorted(_bound(schema.pre_pos, args), key=str)
                if facts is not None and any(f.predicate in self.static and f not in facts for f in needs):
                    continue
                for fact in needs:
                    if fact not in reached and fact not in seen:
                        seen.add(fact)
                        found.append(fact)
                        queue.append(fact)
        return found

    def _achievers(self, wanted: Fact) -> Iterator[tuple[ActionSchema, tuple[str, ...]]]:
        """Yield the action instances that add ``wanted``."""
        for schema in self.schemas:
            for predicate, terms in schema.add:
                if predicate != wanted.predicate:
                    continue
                start: Binding = (None,) * len(schema.parameters)
                binding = self._unify(schema, terms, wanted.args, start)
                if binding is not None:
                    for args in self._filled(schema, binding):
                        yield schema, args

    def _shrink(self, candidates: list[Fact], helps: Oracle, budget: list[int]) -> list[Fact]:
        """Drop what the goal facts do not need: static facts, then predicates, then single facts."""
        kept = list(candidates)
        static = [f for f in kept if f.predicate in self.static]
        if static and helps([f for f in kept if f.predicate not in self.static]):
            kept = [f for f in kept if f.predicate not in self.static]
        for predicate in dict.fromkeys(f.predicate for f in kept):
            if budget[0] <= 0:
                break
            group = [f for f in kept if f.predicate == predicate]
            rest = [f for f in kept if f.predicate != predicate]
            if helps(rest):
                kept = rest
            elif len(group) <= MAX_SINGLES:
                for fact in reversed(group):  # the fact met first (the most direct) is tried last
                    if budget[0] <= 0:
                        break
                    without = [f for f in kept if f != fact]
                    if helps(without):
                        kept = without
        return sorted(kept, key=str)

    def _hints(self, missing: Sequence[Fact], facts: frozenset[Fact]) -> tuple[str, ...]:
        """Say per predicate what the state lacks: "no tool is mounted", "(hand-empty) is false"."""
        hints = []
        holding = {f.predicate for f in facts}
        for predicate in dict.fromkeys(f.predicate for f in missing):
            types = self.signature.get(predicate, ())
            if len(types) == 1 and predicate not in holding:
                hints.append(f"no {types[0]} is {predicate}")
            else:
                hints.extend(f"{f} is false" for f in missing if f.predicate == predicate)
        return tuple(hints)


class _Index:
    """Facts by predicate and by (predicate, argument position, object), for the joins."""

    def __init__(self, facts: Iterable[Fact] = ()) -> None:
        self.by_predicate: dict[str, set[Fact]] = defaultdict(set)
        self.by_argument: dict[tuple[str, int, str], set[Fact]] = defaultdict(set)
        for fact in facts:
            self.add(fact)

    def add(self, fact: Fact) -> None:
        self.by_predicate[fact.predicate].add(fact)
        for position, arg in enumerate(fact.args):
            self.by_argument[(fact.predicate, position, arg)].add(fact)

    def size(self, predicate: str) -> int:
        found = self.by_predicate.get(predicate)
        return len(found) if found else 0

    def matching(self, predicate: str, terms: Sequence[tuple[str, int | str]], binding: Binding) -> set[Fact]:
        """Return the facts of ``predicate`` that can match ``terms``: by a known argument if any."""
        for position, (kind, value) in enumerate(terms):
            known = str(value) if kind == "const" else binding[int(value)]
            if known is not None:
                return self.by_argument.get((predicate, position, known), _NONE)
        return self.by_predicate.get(predicate, _NONE)


_NONE: set[Fact] = set()


def _bound(templates: Iterable[AtomTemplate], args: Sequence[str]) -> Iterator[Fact]:
    for predicate, terms in templates:
        yield Fact(predicate, tuple(args[int(v)] if kind == "param" else str(v) for kind, v in terms))


def _static_predicates(schemas: Sequence[ActionSchema]) -> frozenset[str]:
    """Return the predicates of preconditions that no action adds or deletes."""
    changed = {p for s in schemas for p, _ in (*s.add, *s.delete)}
    used = {p for s in schemas for p, _ in (*s.pre_pos, *s.pre_neg)}
    return frozenset(used - changed)


def _predicate_types(schema: ActionSchema) -> Iterator[tuple[str, tuple[str, ...]]]:
    """Yield each predicate the schema names with its argument types, where its parameters say them."""
    for predicate, terms in (*schema.pre_pos, *schema.pre_neg, *schema.add, *schema.delete):
        if all(kind == "param" for kind, _ in terms):
            yield predicate, tuple(schema.parameter_types[int(v)] for _, v in terms)


def _listed(facts: Sequence[Fact], shown: int) -> str:
    text = ", ".join(str(f) for f in facts[:shown])
    return text + (f" and {len(facts) - shown} more" if len(facts) > shown else "")

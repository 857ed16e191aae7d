"""Plan a whole pack as a sequence of one-fastener plans, re-used across replans.

Why this design (the replan latency target is 10 ms at 64 fasteners): the
domain serialises the tool — ``mate``/``explore`` commit it to one fastener and
only ``deposit``/``retract`` free it — so a pack plan is a concatenation of
per-fastener plans linked only through the tool facts (mounted, hand-empty,
tool-idle). We therefore

1. order the fasteners and choose each one's tool (``planner/tool_groups.py``):
   the one the tool is committed to (or holds) first, then those to hand over,
   then those the mounted tool turns, then group by group (one tool change per
   group);
2. abstract each fastener to a *signature*: its own facts (of its ``turns``
   facts only its group's tool) and those of the obstacles over it, renamed
   canonically (``f``, ``o1``…), plus the tool facts reached after the
   fasteners before it;
3. look the signature up in a template cache; on a miss, solve the one-fastener
   problem with the configured engine (validated by unified-planning's
   validator inside :func:`planner.engines.solve`) and store the template;
4. instantiate and concatenate the templates, and check the composed plan on
   the full grounded state with the STRIPS model (applicability of every step
   and the goal), so that a composition error can never be dispatched.

The check is exact and incremental. A fastener's steps read and write only the
facts of their preconditions and effects (its *relevant* facts); simulating them
on the state restricted to those facts decides applicability and gives the same
changes as simulating them on the whole state. The relevant facts are the
fastener's own (those that end with its name), the tool facts and, in a domain
that has them, a few others; the first two are the key of a memo of composed
segments, the others are looked up in the state. So a replan costs a dict
look-up per fastener, a walk over the steps only of the fasteners whose facts
changed, and, rarely, one small solve. ``monolithic=True`` plans the whole pack
in one engine call instead (the baseline the benchmark compares against).
"""

from __future__ import annotations

import time
from collections.abc import Collection, Iterable, Mapping, MutableMapping
from dataclasses import dataclass, field

from unified_planning.engines import PlanGenerationResultStatus

from domain.errors import PlanValidationError
from domain.ground_action import GroundAction
from domain.state import Fact, State, unary
from planner.engines import DEFAULT_ENGINE, SOLVED, solve
from planner.problem_builder import DomainModel, done_goal, initial_facts, pack_objects
from planner.strips_model import StripsModel
from planner.tool_groups import tool_groups

GLOBAL_PREDICATES = frozenset({"mounted", "hand-empty", "tool-idle"})
Signature = tuple[str, frozenset[Fact]]
PROVEN = frozenset({PlanGenerationResultStatus.UNSOLVABLE_PROVEN})
SEGMENT_LIMIT = 50_000  # composed segments a planner keeps (a long-lived service meets many packs)


@dataclass(frozen=True)
class Template:
    """A validated one-fastener plan over canonical names, or why there is none."""

    plan: tuple[GroundAction, ...]
    status: PlanGenerationResultStatus
    reason: str = ""


@dataclass(frozen=True)
class PackPlan:
    """A composed plan for the pack, with what it cost and which fasteners have no plan."""

    plan: tuple[GroundAction, ...]
    engine: str
    seconds: float
    solver_calls: int
    cache_hits: int
    unsolvable: Mapping[str, str] = field(default_factory=dict)

    @property
    def solved(self) -> bool:
        """Return whether every fastener got a plan."""
        return not self.unsolvable


@dataclass(frozen=True)
class _Segment:
    """One fastener's instantiated steps, the facts they read or write, and how they compose."""

    steps: tuple[GroundAction, ...]
    unsolvable: str = ""  # why the fastener has no plan ('' when it has one)
    outside: frozenset[Fact] = frozenset()  # relevant facts neither the fastener's own nor tool facts
    relevant: frozenset[Fact] = frozenset()
    # the outside facts that held -> what the steps change, or why they do not compose
    outcomes: dict[frozenset[Fact], _Change | str] = field(default_factory=dict, compare=False)


@dataclass(frozen=True)
class _Change:
    """What a segment's steps delete and add, split by the fastener whose own facts they are."""

    deleted: frozenset[Fact]
    added: frozenset[Fact]
    by_object: tuple[tuple[str, frozenset[Fact], frozenset[Fact]], ...]  # last argument, deleted, added
    tools: frozenset[Fact] | None  # tool facts deleted and added, None when none changes

    @classmethod
    def of(cls, deleted: frozenset[Fact], added: frozenset[Fact]) -> _Change:
        """Return the change, split once by last argument (a replan applies it many times)."""
        names = sorted({f.args[-1] for f in deleted | added if f.args})
        split = tuple(
            (n, frozenset(f for f in deleted if f.args[-1:] == (n,)),
             frozenset(f for f in added if f.args[-1:] == (n,)))
            for n in names
        )
        tools = frozenset(f for f in deleted | added if f.predicate in GLOBAL_PREDICATES)
        return cls(deleted, added, split, tools or None)

    def apply(
        self, own: dict[str, frozenset[Fact]], tools: frozenset[Fact], fasteners: Collection[str]
    ) -> frozenset[Fact]:
        """Apply the change to the index of the fasteners' own facts; return the tool facts after it."""
        for name, gone, new in self.by_object:
            if name in fasteners:
                own[name] = (own.get(name, frozenset()) - gone) | new
        if self.tools is None:
            return tools
        return (tools - self.deleted) | frozenset(f for f in self.added if f.predicate in GLOBAL_PREDICATES)


class PackPlanner:
    """Plan all fasteners of a state to ``done``, decomposed per fastener with a template cache."""

    def __init__(
        self,
        model: DomainModel,
        sensed_by: Mapping[str, str],
        engine: str = DEFAULT_ENGINE,
        time_limit: float | None = None,
        monolithic: bool = False,
        templates: MutableMapping[Signature, Template] | None = None,
        tested_by: Mapping[str, str] | None = None,
        tested_on: Mapping[str, Collection[str]] | None = None,
    ) -> None:
        self.model = model
        self.sensed_by = dict(sensed_by)
        self.tested_by = dict(tested_by or {})
        self.tested_on = {p: frozenset(kinds) for p, kinds in (tested_on or {}).items()}
        self.engine = engine
        self.time_limit = time_limit
        self.monolithic = monolithic
        # solved templates; a caller may share one dict between planners of one domain, engine and
        # sensing map (a replay of many traces does)
        self.templates: MutableMapping[Signature, Template] = {} if templates is None else templates
        # (fastener, tool, its own facts, the tool facts before it) -> its composed segment
        self._segments: dict[tuple[str, str | None, frozenset[Fact], frozenset[Fact]], _Segment] = {}

    def plan(
        self, state: State, fasteners: Iterable[str] | None = None, exhausted: Collection[Fact] = ()
    ) -> PackPlan:
        """Return a plan that makes every fastener in ``fasteners`` (default all) done.

        ``exhausted`` holds the knowledge facts whose sensing action looked again without deciding
        (:func:`~planner.problem_builder.initial_facts`).
        """
        start = time.perf_counter()
        facts = self.initial_facts(state, exhausted)
        targets = tuple(fasteners) if fasteners is not None else tuple(state.fasteners)
        if self.monolithic:
            return self._plan_whole(state, facts, targets, start)
        return self._plan_decomposed(state, facts, targets, start)

    def initial_facts(self, state: State, exhausted: Collection[Fact] = ()) -> frozenset[Fact]:
        """Return the facts a plan of ``state`` starts from (unknown ones sensed, tested or closed)."""
        return initial_facts(state, self.sensed_by, self.tested_by, exhausted, self.tested_on)

    def _plan_whole(
        self, state: State, facts: frozenset[Fact], targets: tuple[str, ...], start: float
    ) -> PackPlan:
        goal = done_goal(targets)
        problem = self.model.build(facts, pack_objects(state), goal)
        result = solve(problem, self.engine, self.time_limit)
        unsolvable = (
            {} if result.solved else {t: result.reason for t in targets if Fact("done", (t,)) not in facts}
        )
        return PackPlan(result.plan, self.engine, time.perf_counter() - start, 1, 0, unsolvable)

    def _plan_decomposed(
        self, state: State, facts: frozenset[Fact], targets: tuple[str, ...], start: float
    ) -> PackPlan:
        plan: list[GroundAction] = []
        unsolvable: dict[str, str] = {}
        calls = hits = 0
        own = facts_by_fastener(facts, state.fasteners)
        tools = frozenset(f for f in facts if f.predicate in GLOBAL_PREDICATES)
        current = set(facts)
        if len(self._segments) >= SEGMENT_LIMIT:
            self._segments.clear()
        for slot in tool_groups(facts, targets):
            fid = slot.fastener
            mine = own.get(fid, frozenset())
            if unary("done", fid) in mine:
                continue
            key = (fid, slot.tool, mine, tools)
            segment = self._segments.get(key)
            if segment is None:
                segment, solved, keep = self._segment(fid, slot.tool, mine, tools)
                if keep:
                    self._segments[key] = segment
                calls += solved
                hits += not solved
            else:
                hits += 1
            if segment.unsolvable:
                unsolvable[fid] = segment.unsolvable
                continue
            change = _compose(self.model.strips, segment, current)
            if isinstance(change, str):
                unsolvable[fid] = f"template does not compose: {change}"
                continue
            current.difference_update(change.deleted)
            current.update(change.added)
            tools = change.apply(own, tools, state.fasteners)
            plan.extend(segment.steps)
        goal = (unary("done", f) for f in targets if f not in unsolvable)
        unmet = sorted(str(g) for g in goal if g not in current)
        if unmet:
            raise PlanValidationError(f"plan ends without goal facts {unmet}")
        return PackPlan(tuple(plan), self.engine, time.perf_counter() - start, calls, hits, unsolvable)

    def _segment(
        self, fid: str, tool: str | None, own: frozenset[Fact], tools: frozenset[Fact]
    ) -> tuple[_Segment, bool, bool]:
        """Return the fastener's segment, whether its template was solved now, and whether to keep it.

        A template that timed out is not stored, nor its segment: it may succeed with more time.
        """
        signature, names = _signature(own, tools, fid, tool)
        template = self.templates.get(signature)
        solved = template is None
        if template is None:
            template = self._solve_template(signature, names)
        if template.status not in SOLVED:
            return _Segment((), template.reason or "no plan"), solved, signature in self.templates
        steps = tuple(GroundAction(a.name, tuple(names.get(x, x) for x in a.args)) for a in template.plan)
        relevant: set[Fact] = set()
        for step in steps:
            eff = self.model.strips.effects(step)
            relevant.update(eff.pre_pos, eff.pre_neg, eff.add, eff.delete)
        outside = frozenset(
            f for f in relevant if f.predicate not in GLOBAL_PREDICATES and not (f.args and f.args[-1] == fid)
        )
        return _Segment(steps, "", outside, frozenset(relevant)), solved, True

    def _solve_template(self, signature: Signature, names: Mapping[str, str]) -> Template:
        _, canonical_facts = signature
        objects = {"f": "fastener"}
        objects.update({c: "obstacle" for c in names if c.startswith("o")})
        problem = self.model.build(canonical_facts, objects, [Fact("done", ("f",))], name="fastener")
        result = solve(problem, self.engine, self.time_limit)
        template = Template(result.plan, result.status, result.reason)
        if result.solved or result.status in PROVEN:
            self.templates[signature] = template  # a timeout may succeed with more time: not cached
        return template


def facts_by_fastener(facts: Iterable[Fact], fasteners: Iterable[str]) -> dict[str, frozenset[Fact]]:
    """Return each fastener's own facts: those whose last argument is its name."""
    names = set(fasteners)
    grouped: dict[str, list[Fact]] = {}
    for fact in facts:
        if fact.args and fact.args[-1] in names:
            grouped.setdefault(fact.args[-1], []).append(fact)
    return {name: frozenset(group) for name, group in grouped.items()}


def _compose(strips: StripsModel, segment: _Segment, current: set[Fact]) -> _Change | str:
    """Return what the segment's steps change in ``current``, or why they do not apply.

    The steps are simulated on ``current`` restricted to their relevant facts: the same
    applicability and the same changes as on the whole state, at the cost of the segment.
    """
    held = frozenset(f for f in segment.outside if f in current)
    known = segment.outcomes.get(held)
    if known is None:
        before = frozenset(f for f in segment.relevant if f in current)
        try:
            after = strips.simulate(before, segment.steps)
            known = _Change.of(before - after, after - before)
        except PlanValidationError as exc:
            known = str(exc)
        segment.outcomes[held] = known
    return known


def signature_of(
    facts: frozenset[Fact], fastener: str, tool: str | None = None
) -> tuple[Signature, dict[str, str]]:
    """Abstract one fastener's facts to canonical names; return the signature and canonical -> real.

    With ``tool``, the fastener is planned with that tool: its other ``turns`` facts are left out.
    """
    own = frozenset(f for f in facts if f.args and f.args[-1] == fastener)
    tools = frozenset(f for f in facts if f.predicate in GLOBAL_PREDICATES)
    return _signature(own, tools, fastener, tool)


def _signature(
    own: frozenset[Fact], tools: frozenset[Fact], fastener: str, tool: str | None
) -> tuple[Signature, dict[str, str]]:
    mine = [f for f in own if tool is None or f.predicate != "turns" or f.args[0] == tool]
    obstacles = sorted({f.args[0] for f in mine if f.predicate == "obstructs"})
    rename = {fastener: "f", **{o: f"o{i + 1}" for i, o in enumerate(obstacles)}}
    canonical = frozenset(Fact(f.predicate, tuple(rename.get(a, a) for a in f.args)) for f in mine)
    kind = "screw" if unary("is-screw", fastener) in own else "nut"
    return (kind, canonical | tools), {v: k for k, v in rename.items()}

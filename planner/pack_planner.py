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

A replan after one action changes one fastener's signature at most, so it costs
dict look-ups plus, rarely, one small solve. ``monolithic=True`` plans the whole
pack in one engine call instead (the baseline the benchmark compares against).
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping, MutableMapping
from dataclasses import dataclass, field

from unified_planning.engines import PlanGenerationResultStatus

from domain.errors import PlanValidationError
from domain.ground_action import GroundAction
from domain.state import Fact, State
from planner.engines import DEFAULT_ENGINE, SOLVED, solve
from planner.problem_builder import DomainModel, done_goal, initial_facts, pack_objects
from planner.tool_groups import tool_groups

GLOBAL_PREDICATES = frozenset({"mounted", "hand-empty", "tool-idle"})
Signature = tuple[str, frozenset[Fact]]
PROVEN = frozenset({PlanGenerationResultStatus.UNSOLVABLE_PROVEN})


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
    ) -> None:
        self.model = model
        self.sensed_by = dict(sensed_by)
        self.engine = engine
        self.time_limit = time_limit
        self.monolithic = monolithic
        # solved templates; a caller may share one dict between planners of one domain, engine and
        # sensing map (a replay of many traces does)
        self.templates: MutableMapping[Signature, Template] = {} if templates is None else templates

    def plan(self, state: State, fasteners: Iterable[str] | None = None) -> PackPlan:
        """Return a plan that makes every fastener in ``fasteners`` (default all) done."""
        start = time.perf_counter()
        facts = initial_facts(state, self.sensed_by)
        targets = tuple(fasteners) if fasteners is not None else tuple(state.fasteners)
        if self.monolithic:
            return self._plan_whole(state, facts, targets, start)
        return self._plan_decomposed(state, facts, targets, start)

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
        current = facts
        for slot in tool_groups(facts, targets):
            fid = slot.fastener
            if Fact("done", (fid,)) in current:
                continue
            signature, names = signature_of(current, fid, slot.tool)
            template = self.templates.get(signature)
            if template is None:
                template = self._solve_template(signature, names)
                calls += 1
            else:
                hits += 1
            if template.status not in SOLVED:
                unsolvable[fid] = template.reason
                continue
            steps = [GroundAction(a.name, tuple(names.get(x, x) for x in a.args)) for a in template.plan]
            try:
                current = self.model.strips.simulate(current, steps)
            except PlanValidationError as exc:
                unsolvable[fid] = f"template does not compose: {exc}"
                continue
            plan.extend(steps)
        self.model.strips.check(facts, plan, [Fact("done", (f,)) for f in targets if f not in unsolvable])
        return PackPlan(tuple(plan), self.engine, time.perf_counter() - start, calls, hits, unsolvable)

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


def signature_of(
    facts: frozenset[Fact], fastener: str, tool: str | None = None
) -> tuple[Signature, dict[str, str]]:
    """Abstract one fastener's facts to canonical names; return the signature and canonical -> real.

    With ``tool``, the fastener is planned with that tool: its other ``turns`` facts are left out.
    """
    own = [
        f for f in facts
        if f.args and f.args[-1] == fastener and (tool is None or f.predicate != "turns" or f.args[0] == tool)
    ]
    obstacles = sorted({f.args[0] for f in own if f.predicate == "obstructs"})
    rename = {fastener: "f", **{o: f"o{i + 1}" for i, o in enumerate(obstacles)}}
    canonical = frozenset(Fact(f.predicate, tuple(rename.get(a, a) for a in f.args)) for f in own)
    global_facts = frozenset(f for f in facts if f.predicate in GLOBAL_PREDICATES)
    kind = "screw" if Fact("is-screw", (fastener,)) in facts else "nut"
    return (kind, canonical | global_facts), {v: k for k, v in rename.items()}

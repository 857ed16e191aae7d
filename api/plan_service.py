"""Plan requests: read the input, choose an engine, solve, validate, explain.

PDDL text goes through :func:`planner.pddl_text.read_pddl` and :func:`planner.engines.solve`
(unified-planning's validator accepts every plan before it is returned). A state of the
disassembly domain goes through the decomposed :class:`~planner.pack_planner.PackPlanner`,
whose template cache is shared by all requests of the process, and its plan is explained on
the STRIPS model; a state whose goal has no plan is explained by the delete relaxation
(:mod:`planner.goal_reachability`): which goal facts are unreachable and which missing facts
would make them reachable. ``auto`` tries the engines of :data:`AUTO_PDDL_ENGINES` in order, moving on
when one cannot take the problem or returns a plan the validator rejects.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import lru_cache

from unified_planning.exceptions import UPException
from unified_planning.model import Problem

from api.schemas.plans import (
    ConditionPublic,
    ExplanationPublic,
    PddlPlanCreate,
    PlanPublic,
    StatePlanCreate,
    StepPublic,
    TimingsPublic,
    UnreachablePublic,
)
from domain.errors import InvalidStateError, TemplateMissError, UnsupportedPddlError, lookup
from domain.ground_action import GroundAction
from domain.state import Belief, Fact, State
from domain.tool_rack import DEFAULT_TOOL
from planner.action_costs import without_costs
from planner.engines import DEFAULT_ENGINE, SOLVED, Phase, SolveResult, solve, to_up_plan
from planner.explanation import ConditionCheck, PlanExplanation, explain_plan, explain_strips
from planner.goal_reachability import RelaxedReachability, Unreachable
from planner.ipc_plan import ipc_plan_text
from planner.pack_planner import PackPlanner, Template
from planner.pddl_text import ParsedDomains, read_pddl
from planner.problem_builder import DomainModel, done_goal, initial_facts, pack_objects
from predicates.grounding import SENSED_BY, THRESHOLDS

# Measured on 70 mixed IPC problems (tests/api/data/ipc): fast-downward after compilers solved 70/70.
AUTO_PDDL_ENGINES = ("fast-downward", "tamer", "pyperplan")
AUTO_STATE_ENGINE = DEFAULT_ENGINE  # one-fastener templates: in-process pyperplan beats a subprocess
UP_VALIDATOR = "unified-planning sequential_plan_validator"
SHOWN_FACTS = 50  # goal and missing facts listed in an answer: a body never grows with the pack
TEMPLATE_VALIDATOR = "unified-planning validator per fastener template + STRIPS check of the composed plan"


class _CachedOnlyPlanner(PackPlanner):
    """A pack planner that never calls an engine: it raises on a template cache miss."""

    def _solve_template(self, signature: tuple[str, frozenset[Fact]], names: Mapping[str, str]) -> Template:
        raise TemplateMissError(signature[0])


@dataclass(frozen=True)
class _Timer:
    start: float

    def lap(self) -> float:
        return time.perf_counter() - self.start


class PlanService:
    """Answers plan requests; one per process, so the template caches are shared."""

    def __init__(self, time_cap: float, model: DomainModel | None = None) -> None:
        self.time_cap = time_cap
        self.model = model or DomainModel()
        self.templates: dict[str, dict[tuple[str, frozenset[Fact]], Template]] = {}
        self.predicates = {f.name: len(f.signature) for f in self.model.base.fluents}
        self.domains = ParsedDomains()
        # template misses run one at a time: one thread fills the template cache, and engine
        # calls of a process are serialised anyway (planner/engines.py)
        self._engine_calls = threading.Lock()

    def limit(self, requested: float | None) -> float:
        """Return the time limit of one call: the request's, capped by the service's."""
        return self.time_cap if requested is None else min(requested, self.time_cap)

    def plan_pddl(self, request: PddlPlanCreate, phase: Phase | None = None) -> PlanPublic:
        """Read, solve with the chosen (or first able) engine, and explain a PDDL request.

        ``phase`` is told each step as it starts (the solve pool names it when a deadline hits).
        """
        tell = phase or _quiet
        clock = _Timer(time.perf_counter())
        tell("parsing")
        problem = read_pddl(request.domain, request.problem, domains=self.domains)
        read = clock.lap()
        engines = AUTO_PDDL_ENGINES if request.options.engine == "auto" else (request.options.engine,)
        result = self._solve_first(problem, engines, self.limit(request.options.time_limit), tell)
        planned = clock.lap()
        explanation = None
        if result.status in SOLVED:
            tell("explaining the plan")
            explanation = _explained(problem, result)
        return _public_of(result, UP_VALIDATOR).model_copy(
            update={
                "explanation": _explanation_public(explanation),
                "timings": _timings(read, planned, clock.lap()),
            }
        )

    def plan_state(self, request: StatePlanCreate, cached_only: bool = False) -> PlanPublic:
        """Plan a disassembly state: decomposed for ``done`` goals, one engine call otherwise.

        With ``cached_only`` no engine is called: TemplateMissError is raised instead, so that a
        caller on an event loop can plan inline when the cache is warm and off-loop when not; so
        it is for a state without a plan, whose explanation takes a relaxed reachability analysis.
        Calls that may reach an engine run one at a time.
        """
        if cached_only:
            public = self._plan_state(request, cached_only=True)
            if not public.solved:
                raise TemplateMissError("an unsolvable state is explained off the event loop")
            return public
        with self._engine_calls:
            public = self._plan_state(request, cached_only=False)
        return public if public.solved else self._with_unreachable(request, public)

    def _with_unreachable(self, request: StatePlanCreate, public: PlanPublic) -> PlanPublic:
        """Add why the goal has no plan: relaxed-unreachable goal facts and what would reach them."""
        state, goal = self._state_of(request)
        types = {o.name: o.type.name for o in self.model.base.all_objects}  # the tools
        types.update(pack_objects(state))
        analysis = RelaxedReachability(self.model.strips, types)
        found = analysis.explain(initial_facts(state, SENSED_BY), goal)
        if found is None:
            why = "each goal fact is reachable ignoring deletes: a delete or negative precondition blocks it"
            return public.model_copy(update={"reason": f"{public.reason}; {why}"})
        reason = f"{public.reason}; {found.sentence()}"
        return public.model_copy(update={"reason": reason, "unreachable": _unreachable_public(found)})

    def _plan_state(self, request: StatePlanCreate, cached_only: bool) -> PlanPublic:
        clock = _Timer(time.perf_counter())
        state, goal = self._state_of(request)
        facts = initial_facts(state, SENSED_BY)
        read = clock.lap()
        engine = AUTO_STATE_ENGINE if request.options.engine == "auto" else request.options.engine
        limit = self.limit(request.options.time_limit)
        targets = [g.args[0] for g in goal if g.predicate == "done"]
        if len(targets) == len(goal):
            public = self._plan_pack(state, facts, targets, engine, limit, cached_only)
        elif cached_only:
            raise TemplateMissError("a goal other than done needs an engine call")
        else:
            problem = self.model.build(facts, pack_objects(state), goal)
            result = solve(problem, engine, limit)
            public = _public_of(result, UP_VALIDATOR)
        planned = clock.lap()
        explanation = None
        if public.solved:
            plan = [GroundAction.parse(a) for a in public.plan]
            explanation = explain_strips(self.model.strips, facts, plan, goal)
        return public.model_copy(
            update={
                "explanation": _explanation_public(explanation),
                "timings": _timings(read, planned, clock.lap()),
            }
        )

    def _plan_pack(
        self,
        state: State,
        facts: frozenset[Fact],
        targets: list[str],
        engine: str,
        limit: float,
        cached_only: bool,
    ) -> PlanPublic:
        kind = _CachedOnlyPlanner if cached_only else PackPlanner
        planner = kind(self.model, SENSED_BY, engine, limit)
        planner.templates = self.templates.setdefault(engine, {})
        packed = planner.plan(state, targets)
        solved = packed.solved
        return PlanPublic(
            status="solved_satisficing" if solved else "unsolvable_incompletely",
            solved=solved,
            engine=engine,
            compilations=[],
            plan=[str(a) for a in packed.plan] if solved else [],
            plan_text=ipc_plan_text(packed.plan) if solved else "",
            cost=len(packed.plan) if solved else None,
            validated_by=TEMPLATE_VALIDATOR,
            reason="" if solved else "some fasteners have no plan",
            unsolvable=dict(packed.unsolvable),
            solver_calls=packed.solver_calls,
            cache_hits=packed.cache_hits,
            explanation=None,
            timings=_timings(0.0, 0.0, 0.0),
        )

    def _solve_first(
        self, problem: Problem, engines: Iterable[str], limit: float, phase: Phase
    ) -> SolveResult:
        """Solve with the first engine that takes the problem and returns a valid plan.

        The engines share the one time limit: each gets what the ones before it left.
        """
        unsupported: UnsupportedPddlError | None = None
        result: SolveResult | None = None
        end = time.perf_counter() + limit
        for engine in engines:
            left = end - time.perf_counter()
            if result is not None and left <= 0:
                break
            try:
                result = solve(problem, engine, max(left, 0.001), phase)
            except UnsupportedPddlError as error:
                unsupported = unsupported or error
                continue
            if result.status in SOLVED or not result.rejected_plan:
                return result
        if result is not None:
            return result
        assert unsupported is not None
        raise unsupported

    def _state_of(self, request: StatePlanCreate) -> tuple[State, tuple[Fact, ...]]:
        """Check the names of a state request and build the planner's State and goal."""
        spec = request.state
        constants = self.model.constants
        objects = {**{f: "fastener" for f in spec.fasteners}, **{o: "obstacle" for o in spec.obstacles}}
        clash = sorted((set(spec.fasteners) & set(spec.obstacles)) | (set(objects) & constants))
        if clash:
            raise InvalidStateError(f"names used twice or for a tool: {', '.join(clash)}")
        known = set(objects) | constants
        beliefs: dict[Fact, Belief] = {}
        for kind_fact in _kind_facts(spec.fasteners):
            beliefs[kind_fact] = Belief(True)
        for item in spec.facts:
            text, value, confidence = (
                (item, True, 1.0) if isinstance(item, str) else (item.fact, item.value, item.confidence)
            )
            beliefs[self._fact(text, known)] = Belief(value, confidence)
        for tool_fact in _default_tools(spec.fasteners, beliefs):
            beliefs[tool_fact] = Belief(True)
        for predicate in spec.thresholds:
            self._predicate(predicate)
        goal = (
            tuple(self._fact(g, known) for g in request.goal) if request.goal else done_goal(spec.fasteners)
        )
        thresholds = {**THRESHOLDS, **spec.thresholds}
        return State(spec.fasteners, tuple(spec.obstacles), beliefs, thresholds), goal

    def _fact(self, text: str, known: set[str]) -> Fact:
        fact = Fact.parse(text.lower())
        arity = self._predicate(fact.predicate)
        if len(fact.args) != arity:
            raise InvalidStateError(f"{fact} takes {arity} arguments, not {len(fact.args)}")
        unknown = [a for a in fact.args if a not in known]
        if unknown:
            raise InvalidStateError(f"{fact} names unknown objects: {', '.join(unknown)}")
        return fact

    def _predicate(self, name: str) -> int:
        return lookup(self.predicates, name, "predicate")


def _quiet(phase: str) -> None:
    del phase


def _explained(problem: Problem, result: SolveResult) -> PlanExplanation | None:
    """Explain a validated plan; None when unified-planning's simulator cannot walk the problem.

    The plan is valid already (the validator accepted it); an explanation is extra, so a
    problem the simulator refuses answers with the plan and no explanation rather than a fault.
    """
    walkable = without_costs(problem)
    try:
        return explain_plan(walkable, to_up_plan(walkable, result.plan))
    except UPException:
        return None


def _kind_facts(fasteners: Mapping[str, str]) -> list[Fact]:
    """Return the static kind facts the pack drawing gives (``is-screw`` / ``is-nut``)."""
    return [Fact(f"is-{kind}", (fid,)) for fid, kind in fasteners.items()]


def _default_tools(fasteners: Mapping[str, str], beliefs: Mapping[Fact, Belief]) -> list[Fact]:
    """Return ``(turns <tool> f)`` for each fastener the request gives no ``turns`` fact of.

    A state without the drawing's torques gets its kind's standard tool (the nut-runner for a
    screw, the fingers for a nut; domain/tool_rack.py), as the loop grounds a drawing without them.
    """
    given = {f.args[1] for f in beliefs if f.predicate == "turns"}
    return [Fact("turns", (DEFAULT_TOOL[kind], fid)) for fid, kind in fasteners.items() if fid not in given]


def _public_of(result: SolveResult, validator: str) -> PlanPublic:
    return PlanPublic(
        status=result.status.name.lower(),
        solved=result.status in SOLVED,
        engine=result.engine,
        compilations=list(result.compilations),
        plan=[str(a) for a in result.plan],
        plan_text=ipc_plan_text(result.plan, result.cost) if result.status in SOLVED else "",
        cost=result.plan_cost if result.status in SOLVED else None,
        validated_by=validator,
        reason=result.reason,
        explanation=None,
        timings=_timings(0.0, 0.0, 0.0),
    )


def _unreachable_public(found: Unreachable) -> UnreachablePublic:
    return UnreachablePublic(
        goals=[str(g) for g in found.goals[:SHOWN_FACTS]],
        goals_total=len(found.goals),
        missing=[str(f) for f in found.missing[:SHOWN_FACTS]],
        hints=list(found.hints[:SHOWN_FACTS]),
    )


def _timings(read: float, planned: float, total: float) -> TimingsPublic:
    return TimingsPublic(
        read=round(read, 6),
        plan=round(planned - read, 6),
        explain=round(total - planned, 6),
        total=round(total, 6),
    )


@lru_cache(maxsize=4096)
def _conditions_public(checks: tuple[ConditionCheck, ...]) -> tuple[ConditionPublic, ...]:
    """Copy precondition checks into response models (memoised: a plan repeats its schemas' checks).

    The models are shared between answers; nothing mutates a response model once built.
    """
    return tuple(ConditionPublic.model_construct(condition=c.condition, holds=c.holds) for c in checks)


def _explanation_public(explanation: PlanExplanation | None) -> ExplanationPublic | None:
    """Copy an explanation into response models; its fields are typed already, so skip validation."""
    if explanation is None:
        return None
    return ExplanationPublic.model_construct(
        goals=list(explanation.goals),
        goals_reached=explanation.goals_reached,
        steps=[
            StepPublic.model_construct(
                index=s.index,
                action=s.action,
                preconditions=list(_conditions_public(s.preconditions)),
                achieves=list(s.achieves),
                serves=list(s.serves),
            )
            for s in explanation.steps
        ],
    )

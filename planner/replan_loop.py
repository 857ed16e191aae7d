"""The loop: ground → plan → dispatch the first action → re-ground → compare → replan.

Every iteration is one :class:`~planner.trace.TraceStep`. A fastener whose
retry budget is spent, that loops, or that has no plan is marked as needing a
person (with the reason); the planner then plans its retract and hand-over.
It is never counted as removed: only the bin sensor's reading makes ``removed``.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Collection, Mapping, MutableMapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from domain.errors import BackendError, StalledRunError, check_registry
from domain.executor import Executor
from domain.ground_action import GroundAction
from domain.observation import Fault, Observation
from domain.outcome import TRAVEL_OVERRULED, Outcome, Telemetry
from domain.state import Fact, State, unary
from planner.engines import DEFAULT_ENGINE
from planner.pack_planner import PackPlan, PackPlanner, Signature, Template
from planner.problem_builder import DomainModel
from planner.retry_budget import BudgetLedger, RetryBudget
from planner.step_record import SENSING_ACTIONS, belief_text, effect_checks, fact_beliefs, why_of
from planner.trace import (
    EffectCheck,
    FactBelief,
    FastenerOutcome,
    FastenerResult,
    RunStatus,
    TelemetryRef,
    Trace,
    TraceStep,
    Why,
)

Grounder = Callable[[Observation], State]


@dataclass(frozen=True)
class LoopConfig:
    """Frozen configuration of one run of the loop."""

    engine: str = DEFAULT_ENGINE
    time_limit: float | None = None
    max_steps: int = 4000
    budget: RetryBudget = field(default_factory=RetryBudget)
    monolithic: bool = False
    scenario: str = ""
    seed: int = 0
    pack: Mapping[str, Any] = field(default_factory=dict)  # the pack's drawing, copied into the trace


class RunObserver(Protocol):
    """Receives each step as it is recorded (storage, progress bars, event streams)."""

    def on_step(self, trace: Trace, step: TraceStep, telemetry: Telemetry) -> None:
        """Handle one finished step."""
        ...

    def on_event(self, kind: str, payload: Mapping[str, object]) -> None:
        """Handle an event: replan, fastener-outcome, run-finished."""
        ...


class ReplanLoop:
    """Drive an executor until every fastener is removed or handed over."""

    def __init__(
        self,
        executor: Executor,
        grounder: Grounder,
        sensed_by: Mapping[str, str],
        config: LoopConfig | None = None,
        model: DomainModel | None = None,
        observer: RunObserver | None = None,
        should_stop: Callable[[], bool] | None = None,
        templates: MutableMapping[Signature, Template] | None = None,
        tested_by: Mapping[str, str] | None = None,
        tested_on: Mapping[str, Collection[str]] | None = None,
    ) -> None:
        self.executor = executor
        self.ground = grounder
        self.config = config or LoopConfig()
        self.model = model or DomainModel()
        check_registry("primitive", executor.action_names(), self.model.action_names)
        self.planner = PackPlanner(
            self.model, sensed_by, self.config.engine, self.config.time_limit, self.config.monolithic,
            templates, tested_by, tested_on,
        )
        self.observer = observer
        self.should_stop = should_stop or (lambda: False)
        self.ledger = BudgetLedger(self.config.budget)
        # per fastener: the last action dispatched on it, how many times in a row, what it senses
        self._looks: dict[str, tuple[GroundAction, int, frozenset[Fact]]] = {}

    def run(self) -> Trace:
        """Run to completion (or the step limit, or a stop request) and return the trace."""
        cfg = self.config
        trace = Trace(scenario=cfg.scenario, seed=cfg.seed, engine=cfg.engine, pack=dict(cfg.pack))
        wall = time.perf_counter()
        obs = self.executor.initial_observation()
        previous: list[str] = []
        cause = "initial plan"
        finished: set[str] = set()
        try:
            while len(trace.steps) < cfg.max_steps:
                if self.should_stop():
                    trace.status, trace.message = RunStatus.INTERRUPTED, "cancelled"
                    break
                obs, cause, previous, done = self._iterate(trace, obs, previous, cause)
                self._announce_outcomes(obs, finished)
                if done:
                    trace.status = RunStatus.COMPLETED
                    break
            else:
                trace.status, trace.message = RunStatus.STEP_LIMIT, f"stopped after {cfg.max_steps} steps"
        except BackendError as exc:
            trace.status, trace.message = RunStatus.FAILED, f"backend failed: {exc}"
        except StalledRunError as exc:
            trace.status, trace.message = RunStatus.FAILED, f"the run cannot go on: {exc}"
        self._summarise(trace, obs, time.perf_counter() - wall)
        self._emit(
            "run-finished",
            {
                "status": trace.status.value,
                "removed": trace.removed,
                "handed_over": trace.handed_over,
                "replans": trace.replans,
            },
        )
        return trace

    def _iterate(
        self, trace: Trace, obs: Observation, previous: list[str], cause: str
    ) -> tuple[Observation, str, list[str], bool]:
        state = self.ground(obs)
        exhausted = self._exhausted()
        packed = self.planner.plan(state, exhausted=exhausted)
        if packed.unsolvable:
            reasons = {f: self._undecided(state, f, exhausted) or why for f, why in packed.unsolvable.items()}
            marked = self._mark(obs, reasons, Fault.NO_PLAN)
            return marked, f"no plan for {', '.join(sorted(packed.unsolvable))}", previous, False
        plan_text = [str(a) for a in packed.plan]
        if not packed.plan:
            self._record(trace, state, packed, plan_text, None, cause, None, (), 0.0, obs)
            return obs, "", plan_text, True
        action = packed.plan[0]
        fastener = self._fastener_of(action, state)
        spent = self._charge(fastener, action, state)
        if spent and fastener:
            reading = obs.fasteners.get(fastener)
            if reading is not None and reading.fault is Fault.BUDGET and reading.fault_reason == spent:
                # marked already, and the plan for it is the spent action again: nothing is left to do
                last = trace.steps[-1].outcome_reason if trace.steps else ""
                raise StalledRunError(f"{action} cannot be done: {spent} (last: {last or 'no outcome'})")
            marked = self._mark(obs, {fastener: spent}, Fault.BUDGET)
            self._emit("replan", {"cause": spent, "fastener": fastener})
            return marked, spent, previous, False
        plan_changed = plan_text != previous[1:] if previous else True
        if plan_changed and trace.steps:
            trace.replans += 1
            self._emit("replan", {"cause": cause or "plan changed", "step": len(trace.steps)})
        step_cause = cause if plan_changed else ""
        self._note_look(fastener, action, state, exhausted)
        obs, next_cause = self._dispatch(
            trace, obs, state, packed, plan_text, action, step_cause, fastener, exhausted
        )
        return obs, next_cause, plan_text, False

    def _undecided(self, state: State, fastener: str, exhausted: frozenset[Fact]) -> str:
        """Return why a fastener without a plan has none, if looking left a fact of it undecided."""
        sensed_by = self.planner.sensed_by
        undecided = [
            belief_text(state, f)
            for f in sorted(state.unknown_facts())
            if f.args[-1:] == (fastener,) and unary(sensed_by.get(f.predicate, ""), fastener) in exhausted
        ]
        if not undecided:
            return ""
        looks = self.config.budget.looks
        return f"{', '.join(undecided)} after {looks} looks in a row, and nothing to test it by acting"

    def _note_look(
        self, fastener: str | None, action: GroundAction, state: State, exhausted: frozenset[Fact]
    ) -> None:
        """Count ``action`` on its fastener: once more in a row, or the first of a new run.

        An action on the way to testing a fact that the run of looks left undecided (it needs the
        assumed fact: mate before the socket's touch) does not end the run; the test's outcome
        does, when it is grounded.
        """
        if not fastener:
            return
        last = self._looks.get(fastener)
        if last is not None and last[0] == action:
            self._looks[fastener] = (action, last[1] + 1, last[2])
            return
        if last is not None and self._on_a_test(action, state, exhausted):
            return
        knowledge = set(self.planner.sensed_by.values())
        senses = frozenset(f for f in self.model.strips.effects(action).add if f.predicate in knowledge)
        self._looks[fastener] = (action, 1, senses)

    def _on_a_test(self, action: GroundAction, state: State, exhausted: frozenset[Fact]) -> bool:
        """Return whether ``action`` needs a fact assumed so that it be tested by acting."""
        tested_by = self.planner.tested_by
        needed = [f for f in self.model.strips.effects(action).pre_pos if f.predicate in tested_by]
        if not needed:  # most actions: no need to build the plan's facts again
            return False
        unknown, assumed = state.unknown_facts(), self.planner.initial_facts(state, exhausted)
        return any(f in unknown and f in assumed for f in needed)

    def _exhausted(self) -> frozenset[Fact]:
        """Return the knowledge facts whose sensing action looked ``budget.looks`` times in a row."""
        limit = self.config.budget.looks
        return frozenset(f for _, times, senses in self._looks.values() if times >= limit for f in senses)

    def _charge(self, fastener: str | None, action: GroundAction, state: State) -> str:
        """Spend one try of the fastener's budget on ``action``; return why it is spent, if it is."""
        if not fastener:
            return ""
        local = _local_state(state, fastener)
        spent = self.ledger.exhausted(fastener, action.name, local)
        if not spent:
            self.ledger.spend(fastener, action.name, local)
        return spent

    def _dispatch(
        self,
        trace: Trace,
        obs: Observation,
        state: State,
        packed: PackPlan,
        plan_text: list[str],
        action: GroundAction,
        cause: str,
        fastener: str | None,
        exhausted: frozenset[Fact] = frozenset(),
    ) -> tuple[Observation, str]:
        """Run ``action``, re-ground, check its PDDL effects, record the step; return why to replan."""
        start = time.perf_counter()
        outcome = self.executor.execute(action.name, action.args, obs)
        dispatch = time.perf_counter() - start
        obs = merge(obs, outcome)
        checks = effect_checks(self.model.strips.effects(action), self.ground(obs))
        mismatches = [
            f"expected {c.fact} {'true' if c.expected else 'false'}, observed "
            f"{'true' if c.observed else 'false'}"
            for c in checks
            if not c.matched
        ]
        next_cause = outcome.reason if not outcome.ok else "; ".join(mismatches)
        self._record(
            trace, state, packed, plan_text, action, cause, outcome, checks, dispatch, obs, fastener,
            mismatches, exhausted,
        )
        return obs, next_cause

    def _record(
        self,
        trace: Trace,
        state: State,
        packed: PackPlan,
        plan_text: list[str],
        action: GroundAction | None,
        cause: str,
        outcome: Outcome | None,
        checks: Sequence[EffectCheck],
        dispatch: float,
        obs: Observation,
        fastener: str | None = None,
        mismatches: list[str] | None = None,
        exhausted: frozenset[Fact] = frozenset(),
    ) -> None:
        telemetry = outcome.telemetry if outcome else Telemetry()
        refs = [TelemetryRef(name=n, kind="series", values=list(v)) for n, v in telemetry.series.items()]
        refs += [TelemetryRef(name=n, kind="image") for n in telemetry.images]
        goal = [Fact("done", (f,)) for f in state.fasteners]
        step = TraceStep(
            index=len(trace.steps),
            sim_time=self.executor.time(),
            state=fact_beliefs(state),
            plan=plan_text,
            plan_changed=bool(cause) or not trace.steps,
            action=str(action) if action else None,
            fastener=fastener,
            why=why_of(
                self.model.strips, action, state, goal, self.planner.sensed_by, packed.plan, trace.steps,
                self.planner.initial_facts(state, exhausted), self.planner.tested_by,
            )
            if action
            else why_of_done(),
            outcome=outcome.status.value if outcome else "",
            outcome_reason=outcome.reason if outcome else "",
            expected=list(checks),
            mismatches=mismatches or [],
            replan_cause=cause,
            engine=packed.engine,
            plan_ms=packed.seconds * 1000.0,
            dispatch_ms=dispatch * 1000.0,
            sim_seconds=outcome.sim_seconds if outcome else 0.0,
            solver_calls=packed.solver_calls,
            cache_hits=packed.cache_hits,
            telemetry=refs,
        )
        trace.steps.append(step)
        if self.observer is not None:
            self.observer.on_step(trace, step, telemetry)

    def _fastener_of(self, action: GroundAction, state: State) -> str | None:
        return next((a for a in reversed(action.args) if a in state.fasteners), None)

    def _mark(self, obs: Observation, reasons: Mapping[str, str], fault: Fault) -> Observation:
        readings = [obs.fasteners[f].updated(fault=fault, fault_reason=why) for f, why in reasons.items()]
        return obs.with_readings(*readings)

    def _announce_outcomes(self, obs: Observation, finished: set[str]) -> None:
        for fid, reading in obs.fasteners.items():
            if fid not in finished and (reading.in_bin or reading.handed_over):
                finished.add(fid)
                outcome = FastenerOutcome.REMOVED if reading.in_bin else FastenerOutcome.HANDED_OVER
                self._emit(
                    "fastener-outcome",
                    {"fastener": fid, "outcome": outcome.value, "reason": reading.fault_reason},
                )

    def _emit(self, kind: str, payload: Mapping[str, object]) -> None:
        if self.observer is not None:
            self.observer.on_event(kind, payload)

    def _summarise(self, trace: Trace, obs: Observation, wall: float) -> None:
        results = []
        for fid, reading in obs.fasteners.items():
            steps = [s for s in trace.steps if s.fastener == fid]
            if reading.in_bin:
                outcome = FastenerOutcome.REMOVED
            elif reading.handed_over:
                outcome = FastenerOutcome.HANDED_OVER
            else:
                outcome = FastenerOutcome.PENDING
            results.append(
                FastenerResult(
                    id=fid,
                    kind=reading.kind.value,
                    size=reading.size,
                    outcome=outcome,
                    steps=len(steps),
                    sim_seconds=sum(s.sim_seconds for s in steps),
                    reason=reading.fault_reason,
                    position=reading.pose.position if reading.pose else None,
                )
            )
        trace.fasteners = results
        trace.removed = sum(r.outcome is FastenerOutcome.REMOVED for r in results)
        trace.handed_over = sum(r.outcome is FastenerOutcome.HANDED_OVER for r in results)
        trace.sim_seconds = sum(s.sim_seconds for s in trace.steps)
        trace.misjudgments = len(misjudgments(trace.steps))
        trace.disagreements = len(disagreements(trace.steps))
        trace.sensing_actions = sum(
            1 for s in trace.steps if s.action and GroundAction.parse(s.action).name in SENSING_ACTIONS
        )
        trace.wall_seconds = wall


def misjudgments(steps: Sequence[TraceStep]) -> list[tuple[int, str]]:
    """Return (step, fact) for each grounded fact the next step's grounding contradicted.

    A fact counts when a model or rule decided it as known at one step and the next step's
    grounding knows the opposite, or holds it in disagreement (another modality said the
    opposite, predicates/cross_validation.py), while the action dispatched between them was not
    meant to change it: it is not among the action's effects, unless the action only senses (a
    sensing action's effects are what it will find out, not changes it makes). A fastener that
    the action finished (removed or handed over) leaves its facts without contradicting them.
    """
    found = []
    for before, after in zip(steps, steps[1:], strict=False):
        sensing = before.action is not None and GroundAction.parse(before.action).name in SENSING_ACTIONS
        effects = set() if sensing else {c.fact for c in before.expected}
        now = {b.fact: b for b in after.state}
        for belief in before.state:
            if not (belief.source and belief.known) or belief.fact in effects:
                continue
            if _finished(now, belief.fact):
                continue
            later = now.get(belief.fact)
            if later is None:
                contradicted = belief.value
            else:
                contradicted = bool(later.disagreement) or (later.known and later.value != belief.value)
            if contradicted:
                found.append((before.index, belief.fact))
    return found


def disagreements(steps: Sequence[TraceStep]) -> list[tuple[int, str, str]]:
    """Return (step, fact, who said what) for each disagreement of two modalities, when it began.

    Facts grounded from the same two answers (target-clear and the obstructs of its named obstacle)
    share one disagreement: it is counted once, under the first of them. An unfasten whose thread
    verdict the arm's travel overruled (:data:`~domain.outcome.TRAVEL_OVERRULED`) is one too, under
    ``(unfastened f)``: the skill's own two senses disagreed, and its outcome says how it ended.
    """
    found = []
    held: set[tuple[str, str]] = set()
    for step in steps:
        unfastened = step.action is not None and GroundAction.parse(step.action).name == "unfasten"
        if unfastened and step.fastener and TRAVEL_OVERRULED in step.outcome_reason:
            said = step.outcome_reason[step.outcome_reason.index(TRAVEL_OVERRULED):]
            found.append((step.index, f"(unfastened {step.fastener})", said.split(";")[0]))
        now: dict[tuple[str, str], str] = {}
        for b in sorted(step.state, key=lambda b: b.fact):
            if b.disagreement:
                now.setdefault((Fact.parse(b.fact).args[-1], b.disagreement), b.fact)
        found += [(step.index, fact, key[1]) for key, fact in now.items() if key not in held]
        held = set(now)
    return found


def _finished(state: Mapping[str, FactBelief], fact: str) -> bool:
    """Return whether the fastener a fact is about is done (removed or handed over) in ``state``."""
    fastener = Fact.parse(fact).args[-1]
    return any(f"({p} {fastener})" in state for p in ("done", "removed", "handed-over"))


def why_of_done() -> Why:
    """Return the explanation of the final step (nothing left to do)."""
    return Why(summary="every fastener is removed or handed over")


def merge(obs: Observation, outcome: Outcome) -> Observation:
    """Fold an outcome's readings, tool reading and obstacle list into the observation.

    A fault is sticky: once a fastener needs a person, a later reading without a
    fault does not clear it.
    """
    readings = []
    for new in outcome.readings:
        old = obs.fasteners.get(new.fastener_id)
        if old is not None and old.fault is not None and new.fault is None:
            new = new.updated(fault=old.fault, fault_reason=old.fault_reason)
        readings.append(new)
    merged = obs.with_readings(*readings)
    if outcome.tool is not None:
        merged = merged.with_tool(outcome.tool)
    if outcome.obstacles is not None:
        merged = dataclasses.replace(merged, obstacles=outcome.obstacles)
    return merged


def _local_state(state: State, fastener: str | None) -> frozenset[str]:
    if fastener is None:
        return frozenset()
    return frozenset(str(f) for f in state.true_facts() if f.args and f.args[-1] == fastener)

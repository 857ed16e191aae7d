"""Engine registry and one call to solve: compile what the engine lacks, plan, validate.

Names are unified-planning engine names; ``ENGINES`` is the one registry. A
plan is returned only after unified-planning's sequential plan validator
accepted it on the original (uncompiled) problem.

Calls within one process run one at a time (``_UP_CALLS``): unified-planning's environment
(expression walkers and their caches) is shared by the threads of a process and is not
thread-safe. Concurrency comes from processes instead, and every engine call writes only into
a temporary folder of its own (fast-downward's driver writes its translation, ``output.sas``,
into the working directory unless told otherwise, so it is told ``--sas-file`` beside the
call's plan file). A compiler or engine that fails inside unified-planning (unbounded variables
after compiling a quantified conditional effect, a problem its writer cannot write) is an
:class:`~domain.errors.UnsupportedPddlError` naming what it was asked to do, not a crash; an
engine that reads PDDL action costs natively gets them even where unified-planning's kind check
would refuse (``planner/action_costs.py``), and the cost of a plan is the validator's evaluation
of the problem's metric. Isolation of whole requests (their own process, deadline and memory cap)
is the caller's: the service and the ``plan`` command run solves in worker processes
(``api/solve_pool.py``).
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection
from pathlib import Path

import unified_planning.shortcuts as ups
from unified_planning.engines import CompilationKind, PlanGenerationResultStatus, ValidationResultStatus
from unified_planning.engines.results import CompilerResult
from unified_planning.exceptions import UPException
from unified_planning.model import Problem, ProblemKind
from unified_planning.plans import ActionInstance, SequentialPlan

from domain.errors import UnfastenError, UnknownNameError, UnsupportedPddlError, lookup
from domain.ground_action import GroundAction
from planner.action_costs import ACCEPTED, check_integral, cost_metric
from planner.engine_registry import DEFAULT_ENGINE, ENGINES, EngineSpec
from planner.sealed_problem import sealed

ups.get_environment().credits_stream = None

Status = PlanGenerationResultStatus
SOLVED = frozenset({Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY})

Phase = Callable[[str], None]  # told what a solve is doing, for a deadline's message


def _quiet(phase: str) -> None:
    del phase


# Feature test on a problem kind -> the compilation that removes it, in the order they must run.
COMPILATIONS: tuple[tuple[str, Callable[[ProblemKind], bool], CompilationKind], ...] = (
    ("equality", lambda k: k.has_equalities(), CompilationKind.GROUNDING),
    (
        "quantified conditions",
        lambda k: k.has_existential_conditions() or k.has_universal_conditions(),
        CompilationKind.QUANTIFIERS_REMOVING,
    ),
    (
        "conditional effects",
        lambda k: k.has_conditional_effects(),
        CompilationKind.CONDITIONAL_EFFECTS_REMOVING,
    ),
    (
        "disjunctive conditions",
        lambda k: k.has_disjunctive_conditions(),
        CompilationKind.DISJUNCTIVE_CONDITIONS_REMOVING,
    ),
    (
        "negative conditions",
        lambda k: k.has_negative_conditions(),
        CompilationKind.NEGATIVE_CONDITIONS_REMOVING,
    ),
)


@dataclass(frozen=True)
class SolveResult:
    """The outcome of one planning call; ``plan`` is empty unless the status is solved."""

    status: PlanGenerationResultStatus
    plan: tuple[GroundAction, ...]
    engine: str
    seconds: float
    compilations: tuple[str, ...] = ()
    reason: str = ""
    rejected_plan: bool = False  # the engine returned a plan that failed validation
    cost: int | float | None = None  # the metric's value for action costs; None: unit cost

    @property
    def plan_cost(self) -> int | float:
        """Return the plan's cost: the action-cost metric's value, else its length."""
        return len(self.plan) if self.cost is None else self.cost

    @property
    def solved(self) -> bool:
        """Return whether a validated plan was found."""
        return self.status in SOLVED


LEAN_DRIVER = Path(__file__).with_name("fd_lean_driver.py")
_UP_CALLS = threading.RLock()  # a worker process has one thread: never contended there


def compile_for(
    problem: Problem, engine: str, phase: Phase = _quiet
) -> tuple[Problem, list[CompilerResult]]:
    """Apply the compilations ``engine`` needs for ``problem``; raise UnsupportedPddlError if none suffice."""
    spec = lookup(ENGINES, engine, "engine")
    results: list[CompilerResult] = []
    current = sealed(problem)  # the kind is read at every check below: walk it once per problem
    with ups.OneshotPlanner(name=engine) as planner:
        for label, present, kind in COMPILATIONS:
            if not _missing(planner, spec, current.kind):
                break
            if not present(current.kind):
                continue
            phase("grounding" if kind is CompilationKind.GROUNDING else f"compiling away {label}")
            result = _compiled(current, kind, label, engine)
            results.append(result)
            current = sealed(result.problem)  # type: ignore[arg-type]
        missing = _missing(planner, spec, current.kind)
    if missing:
        named = ", ".join(missing)
        raise UnsupportedPddlError(named, f"engine {engine} cannot solve problems with {named}")
    if _native_costs(spec, current):
        check_integral(current, engine)
    return current, results


def _compiled(problem: Problem, kind: CompilationKind, label: str, engine: str) -> CompilerResult:
    """Compile ``kind`` away; a compiler that fails names the feature, not a crash."""
    try:
        with ups.Compiler(problem_kind=problem.kind, compilation_kind=kind) as compiler:
            return compiler.compile(problem, kind)
    except UPException as error:
        raise UnsupportedPddlError(
            label,
            f"engine {engine} needs {label} compiled away, and unified-planning's compiler "
            f"cannot do it for this problem: {_first_line(str(error))}",
        ) from None


def _missing(planner: object, spec: EngineSpec, kind: ProblemKind) -> list[str]:
    """Return the features of ``kind`` the engine lacks (sorted), after what it reads natively.

    unified-planning's ``supports`` decides (it compares kinds across feature versions); the
    names are only for the message.
    """
    if spec.integral_action_costs:
        kind = ProblemKind(kind.features - ACCEPTED, version=kind.version)
    if planner.supports(kind):  # type: ignore[attr-defined]
        return []
    supported = planner.supported_kind().features  # type: ignore[attr-defined]
    return sorted(f for f in kind.features if f not in supported) or ["unknown features"]


def _native_costs(spec: EngineSpec, problem: Problem) -> bool:
    """Return whether the engine gets action costs that unified-planning's kind check refuses."""
    return spec.integral_action_costs and bool(ACCEPTED & problem.kind.features)


def solve(
    problem: Problem,
    engine: str = DEFAULT_ENGINE,
    time_limit: float | None = None,
    phase: Phase = _quiet,
) -> SolveResult:
    """Plan for ``problem`` with ``engine`` within ``time_limit`` seconds, validated before it is returned.

    ``phase`` is told each step (compiling, solving, validating) as it starts. The problem is
    sealed (:mod:`planner.sealed_problem`): it must not be changed afterwards.
    """
    with _UP_CALLS:
        return _solve(problem, engine, time_limit, phase)


def _solve(problem: Problem, engine: str, time_limit: float | None, phase: Phase) -> SolveResult:
    spec = lookup(ENGINES, engine, "engine")
    start = time.perf_counter()
    compiled, chain = compile_for(problem, engine, phase)
    labels = tuple(str(r.engine_name) for r in chain)
    phase(f"solving with {engine}")
    if time_limit is not None and not spec.native_timeout:
        status, raw = _solve_in_child(compiled, chain, engine, time_limit)
    else:
        status, raw = _solve_here(compiled, chain, engine, time_limit)
    seconds = time.perf_counter() - start
    if status not in SOLVED:
        return SolveResult(status, (), engine, seconds, labels, _status_reason(status, time_limit))
    plan = tuple(GroundAction(name, tuple(args)) for name, args in raw)
    phase("validating the plan")
    verdict, cost = checked(problem, plan)
    if verdict:
        reason = f"engine returned an invalid plan: {verdict}"
        return SolveResult(Status.INTERNAL_ERROR, (), engine, seconds, labels, reason, rejected_plan=True)
    return SolveResult(status, plan, engine, time.perf_counter() - start, labels, cost=cost)


def validate(problem: Problem, plan: Sequence[GroundAction]) -> str:
    """Validate ``plan`` with unified-planning's sequential validator; return '' if valid, else why not."""
    return checked(problem, plan)[0]


def checked(problem: Problem, plan: Sequence[GroundAction]) -> tuple[str, int | float | None]:
    """Return why ``plan`` is invalid ('' if valid) and its action-cost metric's value (None: unit cost).

    The validator is named, so it checks problems whose kind it does not declare (action costs
    with undefined values) with a warning, silenced here: the check itself is complete for them.
    """
    try:
        up_plan = to_up_plan(problem, plan)
    except (UnfastenError, KeyError, ValueError) as exc:
        return f"plan does not fit the problem: {exc}", None
    try:
        with _UP_CALLS, warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            with ups.PlanValidator(name="sequential_plan_validator") as validator:
                result = validator.validate(problem, up_plan)
    except UPException as exc:
        return f"the validator cannot check it: {_first_line(str(exc))}", None
    if result.status is not ValidationResultStatus.VALID:
        return str(result.reason or result.inapplicable_action or "invalid"), None
    metric = cost_metric(problem)
    value = (result.metric_evaluations or {}).get(metric) if metric is not None else None
    return "", None if value is None else _number(value)


def _number(value: object) -> int | float:
    """Return a metric value as an int when it is integral."""
    number = float(value)  # type: ignore[arg-type]
    return int(number) if number.is_integer() else number


def to_up_plan(problem: Problem, plan: Sequence[GroundAction]) -> SequentialPlan:
    """Turn ground actions into a unified-planning plan over ``problem``'s objects."""
    actions = {a.name: a for a in problem.actions}
    instances = []
    for step in plan:
        action = actions.get(step.name)
        if action is None:
            raise UnknownNameError("action", step.name, actions)
        instances.append(ActionInstance(action, tuple(problem.object(arg) for arg in step.args)))
    return SequentialPlan(instances)


RawPlan = list[tuple[str, list[str]]]


def _solve_here(
    compiled: Problem, chain: list[CompilerResult], engine: str, time_limit: float | None
) -> tuple[PlanGenerationResultStatus, RawPlan]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # engines warn that they ignore output streams
        with ups.OneshotPlanner(name=engine) as planner:
            _lean_driver(planner)
            # compile_for checked the kind, the costs this engine reads natively included
            planner.skip_checks = _native_costs(ENGINES[engine], compiled)
            try:
                result = planner.solve(compiled, timeout=time_limit or None)
            except UPException as error:
                raise UnsupportedPddlError(
                    "engine input", f"engine {engine} cannot take this problem: {_first_line(str(error))}"
                ) from None
    if result.status not in SOLVED or result.plan is None:
        return result.status, []
    plan = result.plan
    for compiled_step in reversed(chain):
        plan = plan.replace_action_instances(compiled_step.map_back_action_instance)
    return result.status, [
        (ai.action.name, [str(p.object().name) for p in ai.actual_parameters])
        for ai in plan.actions  # type: ignore[attr-defined]
    ]


def _lean_driver(planner: object) -> None:
    """Run Fast Downward through the lean driver, writing its translation beside the plan file.

    unified-planning's PDDL planners run each call in a temporary folder (domain, problem and
    plan file), but Fast Downward's driver writes the translated task to ``output.sas`` in the
    working directory by default (``--sas-file``, www.fast-downward.org/PlannerUsage), so two
    calls in one folder read each other's translation. The driver itself is replaced by
    :mod:`planner.fd_lean_driver` (same translator and search, one interpreter start-up instead
    of three). The override is on this instance only.
    """
    base_cmd = getattr(planner, "_base_cmd", None)
    if base_cmd is None:
        return

    def lean_with_sas_file(plan_filename: str) -> list[str]:
        command: list[str] = base_cmd(plan_filename)
        python, driver, *options = command
        lean = [python, "-S", str(LEAN_DRIVER), str(Path(driver).parent), *options]
        return [*lean, "--sas-file", os.path.join(os.path.dirname(plan_filename), "output.sas")]

    planner._base_cmd = lean_with_sas_file  # type: ignore[attr-defined]


def _child(conn: Connection, compiled: Problem, chain: list[CompilerResult], engine: str) -> None:
    try:
        status, raw = _solve_here(compiled, chain, engine, None)
        conn.send((status.name, raw))
    except Exception as exc:  # noqa: BLE001 - reported to the parent as an internal error
        conn.send(("INTERNAL_ERROR", [("error", [repr(exc)])]))
    finally:
        conn.close()


def _solve_in_child(
    compiled: Problem, chain: list[CompilerResult], engine: str, time_limit: float
) -> tuple[PlanGenerationResultStatus, RawPlan]:
    """Run an engine without native timeout in a forked process that is killed at the limit."""
    ctx = multiprocessing.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, compiled, chain, engine), daemon=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # fork in a multi-threaded process
        proc.start()
    child.close()
    try:
        if not parent.poll(time_limit):
            proc.kill()
            return Status.TIMEOUT, []
        status_name, raw = parent.recv()
    finally:
        proc.join(timeout=5)
        parent.close()
    return Status[status_name], raw


def _status_reason(status: PlanGenerationResultStatus, time_limit: float | None) -> str:
    if status is Status.TIMEOUT:
        return f"no plan within the time limit of {time_limit} s"
    if status in (Status.UNSOLVABLE_PROVEN, Status.UNSOLVABLE_INCOMPLETELY):
        return "the goal is unreachable from this state"
    return f"engine ended with {status.name}"


def _first_line(text: str) -> str:
    return text.strip().splitlines()[0].strip()[:500] if text.strip() else "no message"

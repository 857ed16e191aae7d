"""The plan service in-process: engine fallback, caps, cached-only planning."""

from __future__ import annotations

from pathlib import Path

import pytest
from unified_planning.engines import PlanGenerationResultStatus as Status

import api.plan_service as plan_service
from api.plan_service import PlanService
from api.schemas.plans import PddlPlanCreate, StatePlanCreate
from domain.errors import TemplateMissError, UnsupportedPddlError
from planner.engines import SolveResult, solve

DOMAIN = (Path(__file__).parents[2] / "domain" / "disassembly.pddl").read_text()
PROBLEM = (
    "(define (problem one) (:domain unfasten-disassembly) (:objects s1 - fastener)"
    " (:init (is-screw s1) (turns nut-runner s1) (mounted nut-runner) (hand-empty) (tool-idle))"
    " (:goal (done s1)))"
)


def pddl_request(engine: str = "auto") -> PddlPlanCreate:
    return PddlPlanCreate(kind="pddl", domain=DOMAIN, problem=PROBLEM, options={"engine": engine})


def test_an_engine_with_an_invalid_plan_is_passed_over(monkeypatch: pytest.MonkeyPatch) -> None:
    def fake_solve(problem, engine, limit, phase):  # type: ignore[no-untyped-def]
        if engine == "fast-downward":
            reason = "engine returned an invalid plan: x"
            return SolveResult(Status.INTERNAL_ERROR, (), engine, 0.0, (), reason, rejected_plan=True)
        return solve(problem, engine, limit, phase)

    monkeypatch.setattr(plan_service, "solve", fake_solve)
    answer = PlanService(30.0).plan_pddl(pddl_request())
    assert answer.solved and answer.engine == "tamer"


def test_an_invalid_plan_from_the_asked_engine_is_never_returned(monkeypatch: pytest.MonkeyPatch) -> None:
    reason = "engine returned an invalid plan: x"
    invalid = SolveResult(Status.INTERNAL_ERROR, (), "pyperplan", 0.0, (), reason, rejected_plan=True)
    monkeypatch.setattr(plan_service, "solve", lambda problem, engine, limit, phase: invalid)
    answer = PlanService(30.0).plan_pddl(pddl_request("pyperplan"))
    assert not answer.solved and answer.plan == [] and "invalid plan" in answer.reason


def test_unsupported_everywhere_raises_the_first_engines_reason(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(problem, engine, limit, phase):  # type: ignore[no-untyped-def]
        raise UnsupportedPddlError(f"feature-{engine}", "no")

    monkeypatch.setattr(plan_service, "solve", refuse)
    with pytest.raises(UnsupportedPddlError) as info:
        PlanService(30.0).plan_pddl(pddl_request())
    assert info.value.requirement == "feature-fast-downward"


def test_time_limit_is_the_smaller_of_request_and_cap() -> None:
    service = PlanService(5.0)
    assert service.limit(None) == 5.0 and service.limit(2.0) == 2.0 and service.limit(50.0) == 5.0


def test_cached_only_planning_needs_a_warm_cache() -> None:
    request = StatePlanCreate.model_validate(
        {
            "kind": "state",
            "state": {
                "fasteners": {"s1": "screw"},
                "facts": ["(mounted nut-runner)", "(hand-empty)", "(tool-idle)"],
            },
        }
    )
    service = PlanService(30.0)
    with pytest.raises(TemplateMissError):
        service.plan_state(request, cached_only=True)
    cold = service.plan_state(request)
    warm = service.plan_state(request, cached_only=True)
    assert warm.plan == cold.plan and warm.solver_calls == 0 and warm.cache_hits == 1

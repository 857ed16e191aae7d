"""Action costs from numeric initial values go to fast-downward; what stays unsupported is named.

The travel domain is the shape of the classic IPC action-cost families: a static, partly
defined ``travel-cost`` function charged through ``(increase (total-cost) (travel-cost ?a ?b))``.
"""

from __future__ import annotations

import pytest

from domain.errors import UnsupportedPddlError
from domain.ground_action import GroundAction
from planner.action_costs import ACCEPTED, check_integral, cost_fluents, without_costs
from planner.engines import SOLVED, compile_for, solve, to_up_plan, validate
from planner.explanation import explain_plan
from planner.ipc_plan import ipc_plan_text
from planner.pddl_text import read_pddl

TRAVEL = """(define (domain travel) (:requirements :strips :typing :action-costs)
 (:types place)
 (:predicates (at ?x - place) (road ?a ?b - place))
 (:functions (travel-cost ?a ?b - place) (total-cost))
 (:action move :parameters (?a ?b - place) :precondition (and (at ?a) (road ?a ?b))
   :effect (and (not (at ?a)) (at ?b) (increase (total-cost) (travel-cost ?a ?b)))))"""
COSTS = {("f1", "f2"): 13, ("f2", "f3"): 1, ("f1", "f3"): 20}


MIN_COST = "(:metric minimize (total-cost))"


def trip(costs: dict[tuple[str, str], object] = COSTS, metric: str = MIN_COST) -> str:
    roads = " ".join(f"(road {a} {b})" for a, b in costs)
    values = " ".join(f"(= (travel-cost {a} {b}) {c})" for (a, b), c in costs.items())
    return f"""(define (problem trip) (:domain travel) (:objects f1 f2 f3 - place)
 (:init (at f1) {roads} {values} (= (total-cost) 0)) (:goal (at f3)) {metric})"""


def test_the_problem_is_what_unified_planning_alone_refuses() -> None:
    problem = read_pddl(TRAVEL, trip())
    assert ACCEPTED <= problem.kind.features
    assert {f.name for f in cost_fluents(problem)} == {"travel-cost"}


def test_fast_downward_plans_numeric_action_costs_and_the_cost_is_reported() -> None:
    problem = read_pddl(TRAVEL, trip())
    result = solve(problem, "fast-downward", 30.0)
    assert result.status in SOLVED, result.reason
    assert validate(problem, result.plan) == ""
    expected = sum(COSTS[step.args] for step in result.plan)  # type: ignore[index]
    assert result.cost == expected == result.plan_cost
    assert ipc_plan_text(result.plan, result.cost).endswith(f"; cost = {expected} (general cost)\n")


def test_a_plan_without_action_costs_costs_its_length() -> None:
    result = solve(read_pddl(QUANTIFIED_WHEN, QUANTIFIED_PROBLEM), "fast-downward", 30.0)
    assert result.status in SOLVED and result.cost is None and result.plan_cost == len(result.plan) == 1
    assert ipc_plan_text(result.plan, result.cost) == "(a)\n; cost = 1 (unit cost)\n"


def test_fractional_costs_are_named_as_the_feature() -> None:
    problem = read_pddl(TRAVEL, trip({**COSTS, ("f2", "f3"): 1.5}))
    with pytest.raises(UnsupportedPddlError) as caught:
        compile_for(problem, "fast-downward")
    assert caught.value.requirement == "REAL_NUMBERS_IN_ACTIONS_COST"
    assert "(travel-cost f2 f3) is 3/2" in str(caught.value)


def test_negative_costs_are_refused() -> None:
    with pytest.raises(UnsupportedPddlError, match="non-negative"):
        check_integral(read_pddl(TRAVEL, trip({**COSTS, ("f1", "f3"): -2})), "fast-downward")


def test_engines_without_action_costs_name_the_features() -> None:
    problem = read_pddl(TRAVEL, trip())
    with pytest.raises(UnsupportedPddlError) as caught:
        compile_for(problem, "pyperplan")
    assert "ACTIONS_COST" in caught.value.requirement


def test_a_compound_metric_on_total_time_is_an_unsupported_feature_not_a_syntax_error() -> None:
    metric = "(:metric minimize (+ (* 2 (total-time)) (total-cost)))"
    with pytest.raises(UnsupportedPddlError) as caught:
        read_pddl(TRAVEL, trip(metric=metric))
    assert caught.value.requirement == "total-time metric"
    assert str(caught.value).startswith("problem.pddl:2:")


def test_the_plan_is_explained_on_the_problem_without_its_costs() -> None:
    problem = read_pddl(TRAVEL, trip())
    walkable = without_costs(problem)
    assert "UNDEFINED_INITIAL_NUMERIC" not in walkable.kind.features
    assert not walkable.quality_metrics
    plan = [GroundAction("move", ("f1", "f3"))]
    assert validate(walkable, plan) == ""
    assert explain_plan(walkable, to_up_plan(walkable, plan)).goals_reached


def test_a_problem_with_every_value_defined_is_explained_as_it_is() -> None:
    problem = read_pddl(QUANTIFIED_WHEN, QUANTIFIED_PROBLEM)
    assert without_costs(problem) is problem


QUANTIFIED_WHEN = """(define (domain d) (:requirements :strips :typing :conditional-effects)
 (:types obj) (:predicates (p ?x - obj) (q ?x - obj) (go))
 (:action a :parameters () :precondition (go) :effect (forall (?x - obj) (when (p ?x) (q ?x)))))"""
QUANTIFIED_PROBLEM = """(define (problem pr) (:domain d) (:objects o1 o2 - obj)
 (:init (go) (p o1) (p o2)) (:goal (and (q o1) (q o2))))"""


@pytest.mark.parametrize("engine", ["pyperplan", "tamer"])
def test_a_compiler_error_is_an_unsupported_feature_naming_the_compilation(engine: str) -> None:
    problem = read_pddl(QUANTIFIED_WHEN, QUANTIFIED_PROBLEM)
    with pytest.raises(UnsupportedPddlError) as caught:
        solve(problem, engine, 10.0)
    assert caught.value.requirement == "conditional effects"
    assert "unbounded variables" in str(caught.value)


def test_fast_downward_takes_the_quantified_conditional_effect_natively() -> None:
    result = solve(read_pddl(QUANTIFIED_WHEN, QUANTIFIED_PROBLEM), "fast-downward", 30.0)
    assert result.status in SOLVED and [str(a) for a in result.plan] == ["(a)"]

"""Plan explanations: preconditions as seen, goal facts achieved and served."""

from __future__ import annotations

import pytest
from unified_planning.model import Problem
from unified_planning.plans import ActionInstance, SequentialPlan

from domain.ground_action import GroundAction
from domain.state import Fact, state_from_facts
from planner.engines import to_up_plan
from planner.explanation import explain_plan, explain_strips
from planner.pack_planner import PackPlanner
from planner.pddl_text import read_pddl
from planner.problem_builder import DomainModel, done_goal, initial_facts, pack_objects
from predicates.grounding import SENSED_BY

DOMAIN = """(define (domain chain) (:requirements :strips :negative-preconditions)
 (:predicates (a) (b) (c) (d) (free))
 (:action make-a :parameters () :precondition (and (free) (not (a))) :effect (a))
 (:action make-b :parameters () :precondition (a) :effect (b))
 (:action make-c :parameters () :precondition (free) :effect (c))
 (:action make-d :parameters () :precondition (and (b) (c)) :effect (d)))"""
PROBLEM = "(define (problem p) (:domain chain) (:init (free)) (:goal (and (d) (c))))"


@pytest.fixture
def problem() -> Problem:
    return read_pddl(DOMAIN, PROBLEM)


def plan_of(problem: Problem, *names: str) -> SequentialPlan:
    return SequentialPlan([ActionInstance(problem.action(n)) for n in names])


def test_every_step_is_explained_in_order(problem: Problem) -> None:
    explanation = explain_plan(problem, plan_of(problem, "make-a", "make-b", "make-c", "make-d"))
    assert [s.action for s in explanation.steps] == ["(make-a)", "(make-b)", "(make-c)", "(make-d)"]
    assert explanation.goals == ("(d)", "(c)")
    assert explanation.goals_reached


def test_preconditions_are_grounded_and_checked(problem: Problem) -> None:
    first = explain_plan(problem, plan_of(problem, "make-a", "make-b", "make-c", "make-d")).steps[0]
    assert [(c.condition, c.holds) for c in first.preconditions] == [("(free)", True), ("(not (a))", True)]
    assert first.applicable


def test_achieves_and_serves_follow_causal_links(problem: Problem) -> None:
    steps = explain_plan(problem, plan_of(problem, "make-a", "make-b", "make-c", "make-d")).steps
    assert [s.achieves for s in steps] == [(), (), ("(c)",), ("(d)",)]
    assert steps[0].serves == ("(d)",)  # a -> b -> d
    assert steps[2].serves == ("(d)", "(c)")  # c is a goal and a precondition of make-d


def test_invalid_plan_stops_at_the_failing_step(problem: Problem) -> None:
    explanation = explain_plan(problem, plan_of(problem, "make-b", "make-a"))
    assert len(explanation.steps) == 1
    assert not explanation.steps[0].applicable
    assert explanation.steps[0].preconditions[0].holds is False
    assert not explanation.goals_reached


def test_empty_plan_reports_whether_goals_hold_initially(problem: Problem) -> None:
    explanation = explain_plan(problem, SequentialPlan([]))
    assert explanation.steps == ()
    assert not explanation.goals_reached


def test_parameters_are_substituted() -> None:
    domain = """(define (domain g) (:requirements :strips :typing) (:types box)
     (:predicates (open ?b - box) (seen ?b - box))
     (:action look :parameters (?b - box) :precondition (open ?b) :effect (seen ?b)))"""
    problem = read_pddl(
        domain, "(define (problem q) (:domain g) (:objects b1 b2 - box) (:init (open b2)) (:goal (seen b2)))"
    )
    plan = SequentialPlan([ActionInstance(problem.action("look"), (problem.object("b2"),))])
    step = explain_plan(problem, plan).steps[0]
    assert step.action == "(look b2)"
    assert step.preconditions[0].condition == "(open b2)"
    assert step.achieves == step.serves == ("(seen b2)",)


def test_strips_explanation_agrees_with_the_simulator() -> None:
    model = DomainModel()
    fasteners = {"s1": "screw", "s2": "screw", "n3": "nut"}
    facts = [
        "(is-screw s1)",
        "(is-screw s2)",
        "(is-nut n3)",
        "(turns nut-runner s1)",
        "(turns nut-runner s2)",
        "(turns gripper n3)",
        "(mounted nut-runner)",
        "(hand-empty)",
        "(tool-idle)",
    ]
    state = state_from_facts(fasteners, facts, obstacles=["o1"])
    packed = PackPlanner(model, SENSED_BY).plan(state)
    assert packed.solved and packed.plan
    initial = initial_facts(state, SENSED_BY)
    goal = done_goal(fasteners)
    problem = model.build(initial, pack_objects(state), goal)
    by_simulator = explain_plan(problem, to_up_plan(problem, packed.plan))
    by_sets = explain_strips(model.strips, initial, packed.plan, goal)
    assert by_sets.goals == by_simulator.goals and by_sets.goals_reached and by_simulator.goals_reached
    assert [s.action for s in by_sets.steps] == [s.action for s in by_simulator.steps]
    assert [s.achieves for s in by_sets.steps] == [s.achieves for s in by_simulator.steps]
    assert [s.serves for s in by_sets.steps] == [s.serves for s in by_simulator.steps]
    for a, b in zip(by_sets.steps, by_simulator.steps, strict=True):
        assert {(c.condition, c.holds) for c in a.preconditions} == {
            (c.condition, c.holds) for c in b.preconditions
        }


def test_strips_explanation_stops_at_an_inapplicable_step() -> None:
    model = DomainModel()
    facts = frozenset(state_from_facts({"s1": "screw"}, ["(is-screw s1)"]).true_facts())
    explanation = explain_strips(
        model.strips, facts, [GroundAction("deposit", ("s1",))], [Fact("done", ("s1",))]
    )
    assert len(explanation.steps) == 1 and not explanation.steps[0].applicable
    assert not explanation.goals_reached


def test_the_strips_memo_forgets_past_its_limit_and_answers_the_same(monkeypatch: pytest.MonkeyPatch) -> None:
    import planner.strips_model as strips_model

    model = DomainModel().strips
    action = GroundAction("locate", ("s1",))
    before = model.effects(action)
    monkeypatch.setattr(strips_model, "MEMO_LIMIT", 1)
    other = model.effects(GroundAction("locate", ("s2",)))  # full: the memo is cleared first
    again = model.effects(action)
    assert again == before and again is not before and other != before

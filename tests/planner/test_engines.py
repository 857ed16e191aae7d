import pytest
from unified_planning.engines import PlanGenerationResultStatus as Status

from domain.errors import UnknownNameError
from domain.ground_action import GroundAction
from domain.state import Fact
from planner.engines import ENGINES, solve, validate
from planner.problem_builder import DomainModel

TOOLS = [Fact("mounted", ("nut-runner",)), Fact("hand-empty"), Fact("tool-idle")]


@pytest.fixture(scope="module")
def model():
    return DomainModel()


def screw_and_nut(model):
    facts = TOOLS + [
        Fact("is-screw", ("s1",)),
        Fact("is-nut", ("n1",)),
        Fact("turns", ("nut-runner", "s1")),
        Fact("turns", ("gripper", "n1")),
        Fact("obstructs", ("o1", "s1")),
        Fact("located", ("s1",)),
    ]
    objects = {"s1": "fastener", "n1": "fastener", "o1": "obstacle"}
    return model.build(facts, objects, [Fact("done", ("s1",)), Fact("done", ("n1",))])


@pytest.mark.parametrize("engine", sorted(ENGINES))
def test_each_engine_returns_a_valid_plan(model, engine):
    result = solve(screw_and_nut(model), engine)
    assert result.status in (Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY)
    names = [a.name for a in result.plan]
    assert names.count("change-tool") == 1
    assert {"push", "mate", "insert", "explore", "grasp"} <= set(names)
    assert validate(screw_and_nut(model), result.plan) == ""


def test_unsolvable_goal_is_an_outcome_with_a_reason(model):
    # a screw with no tool that can reach it: the nut-runner is not mounted and changing needs an idle tool
    facts = [Fact("mounted", ("gripper",)), Fact("is-screw", ("s1",)), Fact("hand-empty")]
    problem = model.build(facts, {"s1": "fastener"}, [Fact("removed", ("s1",))])
    result = solve(problem, "fast-downward")
    assert not result.solved
    assert result.plan == ()
    assert "unreachable" in result.reason or result.status.name.startswith("UNSOLVABLE")


def test_time_limit_on_an_engine_without_native_timeout(model):
    drawing = (("is-screw", ()), ("turns", ("nut-runner",)))
    facts = TOOLS + [Fact(p, (*t, f"s{i}")) for i in range(40) for p, t in drawing]
    problem = model.build(
        facts, {f"s{i}": "fastener" for i in range(40)}, [Fact("done", (f"s{i}",)) for i in range(40)]
    )
    result = solve(problem, "pyperplan", time_limit=0.05)
    assert result.status is Status.TIMEOUT
    assert "time limit" in result.reason


def test_unknown_engine_name_suggests(model):
    with pytest.raises(UnknownNameError, match="did you mean 'pyperplan'"):
        solve(screw_and_nut(model), "pyperplam")


def test_invalid_plan_is_reported_by_the_validator(model):
    verdict = validate(screw_and_nut(model), [GroundAction("mate", ("nut-runner", "s1"))])
    assert verdict

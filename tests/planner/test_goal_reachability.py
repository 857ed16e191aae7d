"""The delete relaxation says which goal facts a disassembly state cannot reach, and what is missing."""

from __future__ import annotations

import pytest

from domain.state import Fact
from domain.tool_rack import DEFAULT_TOOL
from planner.goal_reachability import RelaxedReachability
from planner.problem_builder import DomainModel

TOOL_FACTS = (Fact("mounted", ("nut-runner",)), Fact("hand-empty"), Fact("tool-idle"))


@pytest.fixture(scope="module")
def model() -> DomainModel:
    return DomainModel()


def analysis(
    model: DomainModel, fasteners: dict[str, str], obstacles: tuple[str, ...] = ()
) -> RelaxedReachability:
    types = {o.name: o.type.name for o in model.base.all_objects}
    types.update({f: "fastener" for f in fasteners})
    types.update({o: "obstacle" for o in obstacles})
    return RelaxedReachability(model.strips, types)


def kinds(fasteners: dict[str, str]) -> set[Fact]:
    """The drawing's static facts: the kind, and the kind's standard tool turns it."""
    tools = {Fact("turns", (DEFAULT_TOOL[kind], f)) for f, kind in fasteners.items()}
    return {Fact(f"is-{kind}", (f,)) for f, kind in fasteners.items()} | tools


def done(*fasteners: str) -> list[Fact]:
    return [Fact("done", (f,)) for f in fasteners]


@pytest.mark.parametrize(("kind", "tool"), [("screw", "nut-runner"), ("nut", "gripper")])
def test_a_state_without_tool_facts_lacks_a_mounted_tool(model: DomainModel, kind: str, tool: str) -> None:
    pack = {"f1": kind}
    found = analysis(model, pack).explain(frozenset(kinds(pack)), done("f1"))
    assert found is not None
    assert found.goals == (Fact("done", ("f1",)),)
    assert set(found.missing) == {Fact("mounted", (tool,)), Fact("hand-empty"), Fact("tool-idle")}
    assert "no tool is mounted" in found.hints
    assert "(hand-empty) is false" in found.hints
    assert "no tool is mounted" in found.sentence()


def test_a_mounted_tool_leaves_only_the_hand_and_the_idle_tool_missing(model: DomainModel) -> None:
    pack = {"s1": "screw"}
    facts = frozenset({*kinds(pack), Fact("mounted", ("gripper",))})
    found = analysis(model, pack).explain(facts, done("s1"))
    assert found is not None and set(found.missing) == {Fact("hand-empty"), Fact("tool-idle")}
    assert not any("mounted" in hint for hint in found.hints)


def test_a_complete_state_is_reachable(model: DomainModel) -> None:
    pack = {"s1": "screw", "n1": "nut"}
    assert analysis(model, pack).explain(frozenset({*kinds(pack), *TOOL_FACTS}), done("s1", "n1")) is None


def test_the_relaxation_reaches_at_least_what_a_plan_reaches(model: DomainModel) -> None:
    pack = {"s1": "screw"}
    closure = analysis(model, pack).closure({*kinds(pack), *TOOL_FACTS})
    for fact in ("(located s1)", "(committed s1)", "(holding s1)", "(removed s1)", "(done s1)"):
        assert Fact.parse(fact) in closure


def test_a_closure_grown_from_a_closed_set_equals_the_whole_closure(model: DomainModel) -> None:
    pack = {"s1": "screw", "n1": "nut"}
    reach = analysis(model, pack)
    closed = reach.closure(kinds(pack))
    assert reach.closure(TOOL_FACTS, closed=closed) == reach.closure({*kinds(pack), *TOOL_FACTS})


def test_a_goal_only_a_static_fact_reaches_names_that_fact(model: DomainModel) -> None:
    pack = {"s1": "screw"}
    found = analysis(model, pack).explain(frozenset(kinds(pack)), [Fact("handed-over", ("s1",))])
    assert found is not None and found.missing == (Fact("needs-person", ("s1",)),)


def test_a_goal_on_an_object_no_action_takes_has_nothing_to_add(model: DomainModel) -> None:
    pack = {"s1": "screw"}
    found = analysis(model, pack, ("o1",)).explain(frozenset(kinds(pack)), [Fact("obstructs", ("o1", "s1"))])
    assert found is not None and found.missing == () and found.hints == ()
    assert found.sentence() == "(obstructs o1 s1) cannot be reached even ignoring delete effects"


def test_many_unreachable_goals_are_listed_briefly(model: DomainModel) -> None:
    pack = {f"s{i}": "screw" for i in range(40)}
    found = analysis(model, pack).explain(frozenset(kinds(pack)), done(*pack))
    assert found is not None and len(found.goals) == 40
    assert "and 35 more" in found.sentence()
    assert len(found.missing) == 3

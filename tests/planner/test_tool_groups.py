"""The planner chooses each fastener's tool and groups the pack by tool: few changes, honest hand-overs."""

import pytest

from domain.geometry import Pose
from domain.observation import Fault
from domain.robot_backend import FastenerPrior
from domain.state import state_from_facts
from planner.pack_planner import PackPlanner
from planner.problem_builder import DomainModel
from planner.replan_loop import ReplanLoop
from planner.tool_groups import fewest_tool_changes, tool_groups
from planner.trace import FastenerOutcome
from predicates.grounding import SENSED_BY, ground
from primitives.robot_executor import RobotExecutor
from tests.primitives.fake_backend import FakeBackend

# drawing order interleaves the tools: s1, s3 only the high-torque runner, s2, s4 only the nut-runner
TURNS = {
    "s1": ("high-torque-runner",),
    "s2": ("nut-runner",),
    "s3": ("high-torque-runner",),
    "s4": ("nut-runner",),
    "s5": ("nut-runner", "high-torque-runner"),
}


@pytest.fixture(scope="module")
def model() -> DomainModel:
    return DomainModel()


def pack(mounted: str, extra: tuple[str, ...] = ()):
    facts = [f"(mounted {mounted})", "(hand-empty)", "(tool-idle)", *extra]
    facts += [f"(is-screw {f})" for f in TURNS] + [f"(turns {t} {f})" for f, ts in TURNS.items() for t in ts]
    return state_from_facts(dict.fromkeys(TURNS, "screw"), facts)


def changes(plan) -> list[str]:
    return [str(a) for a in plan if a.name == "change-tool"]


@pytest.mark.parametrize(
    ("mounted", "expected"), [("nut-runner", 1), ("gripper", 2), ("high-torque-runner", 1)]
)
def test_the_pack_is_grouped_by_tool_one_change_per_group(model, mounted: str, expected: int) -> None:
    packed = PackPlanner(model, SENSED_BY).plan(pack(mounted))
    assert packed.solved
    assert len(changes(packed.plan)) == expected == fewest_tool_changes(
        {f: set(t) for f, t in TURNS.items()}, mounted
    )


def test_a_fastener_two_tools_turn_is_planned_with_the_mounted_one(model) -> None:
    plan = [str(a) for a in PackPlanner(model, SENSED_BY).plan(pack("nut-runner")).plan]
    assert "(mate nut-runner s5)" in plan
    assert plan.index("(mate nut-runner s5)") < plan.index("(change-tool nut-runner high-torque-runner)")
    slots = tool_groups(pack("nut-runner").true_facts(), TURNS)
    assert [(s.fastener, s.tool) for s in slots] == [
        ("s2", "nut-runner"), ("s4", "nut-runner"), ("s5", "nut-runner"),
        ("s1", "high-torque-runner"), ("s3", "high-torque-runner"),
    ]


def test_a_fastener_no_tool_turns_is_handed_over_first_without_a_tool(model) -> None:
    state = state_from_facts(
        {"s1": "screw", "s2": "screw"},
        ["(mounted gripper)", "(hand-empty)", "(tool-idle)", "(is-screw s1)", "(is-screw s2)",
         "(turns nut-runner s2)", "(needs-person s1)"],
    )
    plan = [str(a) for a in PackPlanner(model, SENSED_BY).plan(state).plan]
    assert plan[0] == "(hand-over s1)"
    assert not any(step.endswith(" s1)") for step in plan[1:])


def test_an_over_torque_fastener_is_handed_over_before_any_attempt() -> None:
    drawing = (
        FastenerPrior("s1", "screw", "M20", Pose((0.0, 0.0, 0.1)), expected_torque=800.0),
        FastenerPrior("n1", "nut", "M20", Pose((0.1, 0.0, 0.1)), expected_torque=200.0),
    )
    executor = RobotExecutor(FakeBackend(drawing))
    first = executor.initial_observation()
    assert {r.fault for r in first.fasteners.values()} == {Fault.BEYOND_TOOLS}
    trace = ReplanLoop(executor, ground, SENSED_BY).run()
    assert [s.action for s in trace.steps if s.action] == ["(hand-over n1)", "(hand-over s1)"]
    for result in trace.fasteners:
        assert result.outcome is FastenerOutcome.HANDED_OVER
        assert "beyond every tool" in result.reason
    screw = next(r for r in trace.fasteners if r.id == "s1")
    assert "800 N·m" in screw.reason and "500 N·m, the high-torque-runner" in screw.reason

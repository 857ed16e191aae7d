"""The tool rack: one table of tools, keyed by the domain's tool constants, and the turns facts from it."""

import re
from importlib import resources

import pytest

from domain.iso_hex import ISO_SIZES
from domain.robot_backend import ToolName
from domain.tool_rack import FINGERS, TOOL_RACK, beyond_every_tool, capable_tools, tools_for
from primitives.cell_config import CellConfig


def domain_tools() -> set[str]:
    text = (resources.files("domain") / "disassembly.pddl").read_text()
    constants = re.search(r"\(:constants([^)]*)\)", text)
    assert constants is not None
    return {name for name in constants.group(1).split() if name not in ("-", "tool")}


def test_every_tool_of_the_domain_is_in_the_rack_and_every_rack_tool_in_the_domain() -> None:
    assert set(TOOL_RACK) == domain_tools() == {t.value for t in ToolName}


def test_every_tool_says_where_its_figures_come_from() -> None:
    for name, tool in TOOL_RACK.items():
        assert tool.name == name and len(tool.source) > 30, name
        assert tool.sizes and tool.kinds and tool.torque > 0, name


@pytest.mark.parametrize(
    ("kind", "size", "torque", "tools"),
    [
        ("screw", "M10", 30.0, ("nut-runner",)),  # a torqued M10 screw: the standard nut-runner
        ("screw", "M16", 110.0, ("high-torque-runner",)),  # sound M16 / M20: beyond 60 N·m
        ("screw", "M20", 200.0, ("high-torque-runner",)),
        ("screw", "M14", 80.0, ("high-torque-runner",)),  # a sound M14: no other spindle turns it
        ("screw", "M16", 40.0, ("nut-runner", "high-torque-runner")),  # either: the planner chooses
        ("nut", "M10", 0.15, ("gripper",)),  # hand-tight: the fingers only
        ("nut", "M10", 30.0, ("deep-socket-runner",)),  # torqued nuts: a deep socket
        ("nut", "M12", 50.0, ("deep-socket-runner",)),
        ("screw", "M20", 800.0, ()),  # beyond every tool: handed over before any attempt
        ("screw", "M24", 340.0, ("high-torque-runner",)),  # a torqued M24: the 500 N·m class
        ("nut", "M20", 200.0, ()),
        ("screw", "M10", None, ("nut-runner",)),  # no torque on the drawing: the kind's tool
        ("nut", "M10", None, ("gripper",)),
    ],
)
def test_turns_facts_follow_the_expected_torque(
    kind: str, size: str, torque: float | None, tools: tuple[str, ...]
) -> None:
    assert tools_for(kind, size, torque) == tools


def test_a_torqued_nut_is_within_no_finger_capacity_and_a_hand_tight_one_within_all() -> None:
    for size in ISO_SIZES:
        if size == "M4":  # 7 mm flats: the gripper's most squeeze gives 0.28 N·m with the margin kept
            assert FINGERS.force(size) == FINGERS.max_force and FINGERS.torque(size) < 0.3
            assert capable_tools("nut", size, 0.3) == ("deep-socket-runner",)
        else:
            assert FINGERS.torque(size) >= 0.3 - 1e-9, size  # M24: the 15 N floor gives more
            assert "gripper" in capable_tools("nut", size, 0.3)
        assert "gripper" in capable_tools("nut", size, 0.15)  # the library's hand-tight nut
        assert "gripper" not in capable_tools("nut", size, 4.0)


def test_the_fingers_grip_model_is_the_cells() -> None:
    cell = CellConfig()
    for size in ISO_SIZES:
        assert cell.nut_grip_force(size) == pytest.approx(FINGERS.force(size))


def test_the_hand_over_reason_names_the_torque_and_the_strongest_tool() -> None:
    why = beyond_every_tool("screw", "M20", 800.0)
    assert "800 N·m" in why and "500 N·m" in why and "high-torque-runner" in why


def test_the_grip_is_sized_on_the_drawings_torque_when_it_gives_one():
    from domain.tool_rack import FINGERS

    # a hand-tight M6 of 0.121 N·m: 1.5 × 0.121 / (1.0 × 10 mm) = 18 N, under the ~25 N where the
    # round fingers' lateral friction starts to trip the wrist guard; the rated 0.3 N·m would ask 45 N
    assert FINGERS.force("M6", 0.121) == pytest.approx(18.15)
    assert FINGERS.force("M6") == pytest.approx(45.0)
    assert FINGERS.force("M6", 2.0) == FINGERS.force("M6")  # never more than the rated torque needs
    assert FINGERS.force("M12", 0.05) == FINGERS.min_force  # never under the lift test's floor


def test_fingers_that_slipped_leave_a_hand_tight_nut_to_the_deep_socket() -> None:
    assert tools_for("nut", "M10", 0.15, fingers_slipped=True) == ("deep-socket-runner",)
    assert tools_for("nut", "M8", None, fingers_slipped=True) == ("deep-socket-runner",)
    assert tools_for("nut", "M10", 200.0, fingers_slipped=True) == ()  # beyond the deep socket too
    # a screw never took the fingers: the slip says nothing about it
    assert tools_for("screw", "M10", 30.0, fingers_slipped=True) == ("nut-runner",)

"""The protective-limit table: one row per PDDL action, each with a reason, inside the cell's limits."""

import re
from importlib import resources

from domain.executor import SafetyLimits
from domain.tool_rack import TOOL_RACK
from primitives.limit_table import SKILL_LIMITS, TOOL_TORQUE, protective_limits


def test_every_action_of_the_domain_has_a_row_and_every_row_an_action() -> None:
    text = (resources.files("domain") / "disassembly.pddl").read_text()
    assert set(SKILL_LIMITS) == set(re.findall(r"\(:action\s+([\w-]+)", text))


def test_every_row_has_a_reason_and_stays_inside_the_cell() -> None:
    cell = SafetyLimits()
    for skill, row in SKILL_LIMITS.items():
        assert len(row.reason) > 20, skill
        limits = protective_limits(skill, cell)
        assert 0 < limits.force <= cell.contact_force and limits.torque == cell.tool_torque
        assert 0 < limits.speed <= 0.25 and limits.skill == skill


def test_a_lower_cell_limit_wins_over_the_table() -> None:
    assert protective_limits("insert", SafetyLimits(contact_force=50.0)).force == 50.0


def test_a_skill_outside_the_table_gets_the_cells_limits() -> None:
    limits = protective_limits("extension-skill", SafetyLimits(contact_force=70.0, tool_torque=40.0))
    assert (limits.force, limits.torque) == (70.0, 40.0)


def test_every_tool_of_the_domain_has_a_torque_row_and_every_row_a_tool() -> None:
    text = (resources.files("domain") / "disassembly.pddl").read_text()
    constants = re.search(r"\(:constants([^)]*)\)", text)
    assert constants is not None
    assert set(TOOL_TORQUE) == {n for n in constants.group(1).split() if n not in ("-", "tool")}


def test_each_spindle_runs_at_its_rated_torque_and_no_more() -> None:
    cell = SafetyLimits()
    for tool, torque in TOOL_TORQUE.items():
        limits = protective_limits("unfasten", cell, tool)
        if TOOL_RACK[tool].spindle:
            assert limits.torque == torque == TOOL_RACK[tool].torque == cell.torque_of(tool)
        else:
            assert torque == 0.0 and limits.torque == cell.tool_torque
    assert protective_limits("unfasten", cell, "high-torque-runner").torque == 500.0
    assert protective_limits("unfasten", SafetyLimits(tool_torques={}), "high-torque-runner").torque == 60.0

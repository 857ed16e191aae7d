"""``unfasten plan`` on an action-cost problem: fast-downward plans it, and the cost is the metric's."""

from __future__ import annotations

import json
from pathlib import Path

from test_service_hardening import COSTS, TRAVEL, trip
from typer.testing import CliRunner

from api.cli import app

runner = CliRunner()


def test_plan_writes_the_general_cost_and_reports_it_in_json(tmp_path: Path) -> None:
    domain, problem, out = tmp_path / "domain.pddl", tmp_path / "problem.pddl", tmp_path / "plan.txt"
    domain.write_text(TRAVEL)
    problem.write_text(trip())
    args = ["plan", str(domain), str(problem), "--engine", "fast-downward", "--json", "-o", str(out)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    payload = json.loads(result.output)
    expected = sum(COSTS[tuple(step.strip("()").split()[1:])] for step in payload["plan"])  # type: ignore[index]
    assert payload["cost"] == expected
    assert out.read_text().endswith(f"; cost = {expected} (general cost)\n")

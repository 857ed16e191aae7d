import json

import pytest
from typer.testing import CliRunner

import domain
from api.cli import app

runner = CliRunner()
PROBLEM = """(define (problem one) (:domain unfasten-disassembly)
  (:objects s1 - fastener)
  (:init (is-screw s1) (mounted nut-runner) (hand-empty) (tool-idle))
  (:goal (done s1)))
"""


@pytest.fixture
def files(tmp_path):
    d = tmp_path / "domain.pddl"
    d.write_text(domain.domain_text())
    p = tmp_path / "problem.pddl"
    p.write_text(PROBLEM)
    return d, p


def test_plan_json_prints_status_plan_engine_seconds(files):
    result = runner.invoke(app, ["plan", str(files[0]), str(files[1]), "--json"])
    assert result.exit_code == 0, result.output
    payload = json.loads(result.output)
    assert payload["status"] == "solved_satisficing"
    assert payload["plan"] == ["(locate s1)", "(mate s1)", "(insert s1)", "(unfasten s1)", "(deposit s1)"]
    assert payload["engine"] == "pyperplan" and payload["seconds"] > 0


@pytest.mark.parametrize("engine", ["fast-downward", "tamer"])
def test_plan_with_other_engines(files, engine):
    result = runner.invoke(app, ["plan", str(files[0]), str(files[1]), "--engine", engine, "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["plan"][-1] == "(deposit s1)"


def test_bad_pddl_names_file_and_line_and_exits_2(files, tmp_path):
    bad = tmp_path / "bad.pddl"
    bad.write_text(PROBLEM.replace("(:goal (done s1)))", "(:goal (done s1))"))
    result = runner.invoke(app, ["plan", str(files[0]), str(bad)])
    assert result.exit_code == 2
    assert "bad.pddl" in result.output


def test_unknown_engine_exits_2_with_suggestion(files):
    result = runner.invoke(app, ["plan", str(files[0]), str(files[1]), "--engine", "fast-downwrd"])
    assert result.exit_code == 2
    assert "did you mean 'fast-downward'" in result.output


def test_help_lists_commands():
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0
    for command in ("plan", "rehearse", "bench"):
        assert command in result.output


def test_rehearse_json_summary(tmp_path):
    trace = tmp_path / "t.json"
    result = runner.invoke(
        app, ["rehearse", "--fasteners", "3", "--seed", "2", "--json", "--trace", str(trace)]
    )
    assert result.exit_code == 0, result.output
    summary = json.loads(result.output)
    assert summary["removed"] + summary["handed_over"] == 3
    assert json.loads(trace.read_text())["steps"]

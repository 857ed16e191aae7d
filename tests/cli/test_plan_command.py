import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

import domain
from api.cli import app

runner = CliRunner()
PROBLEM = """(define (problem one) (:domain unfasten-disassembly)
  (:objects s1 - fastener)
  (:init (is-screw s1) (turns nut-runner s1) (mounted nut-runner) (hand-empty) (tool-idle))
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
    plan = ["(locate s1)", "(mate nut-runner s1)", "(insert s1)", "(unfasten s1)", "(deposit s1)"]
    assert payload["plan"] == plan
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


IPC = Path(__file__).parents[1] / "api" / "data" / "ipc"


def _plan_processes(
    args: list[list[str]], cwd: Path, seeds: list[str]
) -> list[subprocess.CompletedProcess[str]]:
    """Run ``unfasten plan`` once per argument list, all at once, in ``cwd``."""
    unfasten = Path(sys.executable).with_name("unfasten")
    running = [
        subprocess.Popen(
            [str(unfasten), "plan", *a],
            cwd=cwd,
            env={**os.environ, "PYTHONHASHSEED": seed},
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for a, seed in zip(args, seeds, strict=True)
    ]
    done = []
    for process in running:
        out, err = process.communicate(timeout=300)
        done.append(subprocess.CompletedProcess(process.args, process.returncode, out, err))
    return done


def test_four_fast_downward_plans_at_once_in_one_folder(files, tmp_path):
    folder = tmp_path / "cwd"
    folder.mkdir()
    args = [
        [str(files[0]), str(files[1]), "--engine", "fast-downward", "-o", f"plan{i}.txt"] for i in range(4)
    ]
    results = _plan_processes(args, folder, ["0"] * 4)
    assert [r.returncode for r in results] == [0] * 4, [r.stderr[-500:] for r in results]
    expected = (
        "(locate s1)\n(mate nut-runner s1)\n(insert s1)\n(unfasten s1)\n(deposit s1)\n"
        "; cost = 5 (unit cost)\n"
    )
    assert [(folder / f"plan{i}.txt").read_text() for i in range(4)] == [expected] * 4
    assert sorted(p.name for p in folder.iterdir()) == [f"plan{i}.txt" for i in range(4)]


@pytest.mark.parametrize("engine", ["pyperplan", pytest.param("fast-downward", marks=pytest.mark.slow)])
def test_the_same_problem_gives_the_same_plan_whatever_the_hash_seed(tmp_path, engine):
    folder = IPC / "gripper"
    args = [[str(folder / "domain.pddl"), str(folder / "prob01.pddl"), "--engine", engine, "--json"]] * 3
    results = _plan_processes(args, tmp_path, ["1", "2", "3"])
    assert [r.returncode for r in results] == [0] * 3, [r.stderr[-500:] for r in results]
    plans = [json.loads(r.stdout)["plan"] for r in results]
    assert plans[0] and plans == [plans[0]] * 3

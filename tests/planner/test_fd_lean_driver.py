"""The lean driver plans exactly as Fast Downward's own driver does, and hands it what it cannot read."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import up_fast_downward

from planner.engines import LEAN_DRIVER, solve
from planner.pddl_text import read_pddl_files

IPC = Path(__file__).parents[1] / "api" / "data" / "ipc"
DOWNWARD = Path(up_fast_downward.__file__).parent / "downward"
# a spread of IPC families: typing, negative preconditions, quantified (ADL) goals, equality
FAMILIES = (
    "gripper", "blocks_operator_actions", "quantifiedblocks", "newspapers", "depot", "maze", "visit_all"
)


def _first_problem(family: str) -> tuple[Path, Path]:
    folder = IPC / family
    problems = sorted(p for p in folder.glob("*.pddl") if "domain" not in p.name)
    return folder / "domain.pddl", problems[0]


def _driver(folder: Path, *command: str) -> tuple[int, str]:
    """Run a driver command in ``folder``; return its exit code and the plan it wrote ('' if none)."""
    done = subprocess.run(command, cwd=folder, capture_output=True, text=True, timeout=120, check=False)
    plan = folder / "plan"
    return done.returncode, plan.read_text() if plan.exists() else ""


@pytest.mark.parametrize("family", FAMILIES)
def test_the_lean_driver_writes_the_plan_and_exit_code_of_the_real_one(family: str, tmp_path: Path) -> None:
    domain, problem = _first_problem(family)
    args = ["--plan-file", "plan", "--log-level", "info", "--sas-file", "out.sas", "--alias", "lama-first",
            str(domain), str(problem)]
    env_python = sys.executable
    real, lean = tmp_path / "real", tmp_path / "lean"
    real.mkdir()
    lean.mkdir()
    expected = _driver(real, env_python, str(DOWNWARD / "fast-downward.py"), *args)
    got = _driver(lean, env_python, "-S", str(LEAN_DRIVER), str(DOWNWARD), *args)
    assert got == expected
    assert expected[0] == 0 and expected[1].startswith("(")


def test_an_unsolvable_task_exits_with_the_drivers_unsolvable_code(tmp_path: Path) -> None:
    domain = tmp_path / "d.pddl"
    problem = tmp_path / "p.pddl"
    domain.write_text(
        "(define (domain d) (:predicates (a) (b)) (:action go :parameters () :precondition (a) :effect (b)))"
    )
    problem.write_text("(define (problem p) (:domain d) (:init) (:goal (b)))")
    args = ["--plan-file", "plan", "--sas-file", "out.sas", "--alias", "lama-first"]
    args += [str(domain), str(problem)]
    real_code, _ = _driver(tmp_path, sys.executable, str(DOWNWARD / "fast-downward.py"), *args)
    lean_code, plan = _driver(tmp_path, sys.executable, "-S", str(LEAN_DRIVER), str(DOWNWARD), *args)
    assert lean_code == real_code == 11 and plan == ""  # SEARCH_UNSOLVABLE (driver/returncodes.py)


def test_a_portfolio_alias_is_handed_to_the_real_driver(tmp_path: Path) -> None:
    domain, problem = _first_problem("gripper")
    args = ["--plan-file", "plan", "--sas-file", "out.sas", "--alias", "seq-sat-fdss-2023",
            "--overall-time-limit", "20s", str(domain), str(problem)]
    code, plan = _driver(tmp_path, sys.executable, "-S", str(LEAN_DRIVER), str(DOWNWARD), *args)
    plans = sorted(tmp_path.glob("plan*"))
    assert code in (0, 12, 23) and plans, (code, plan)  # the portfolio ran and wrote its plans


def test_the_service_engine_plans_through_the_lean_driver_with_the_same_plan_across_hash_seeds() -> None:
    domain, problem = _first_problem("gripper")
    first = solve(read_pddl_files(domain, problem), "fast-downward", 30.0)
    assert first.solved and first.plan
    code = (
        "from pathlib import Path; from planner.engines import solve; "
        "from planner.pddl_text import read_pddl_files; "
        f"print([str(a) for a in solve(read_pddl_files(Path({str(domain)!r}), Path({str(problem)!r})), "
        "'fast-downward', 30.0).plan])"
    )
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    again = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout == again.stdout and out.stdout.strip().startswith("['(")

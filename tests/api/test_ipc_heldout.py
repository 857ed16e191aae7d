"""Held-out IPC problems: the service solves whatever fast-downward with compilers solves, and every
plan it returns is valid under a validator that shares no code with unified-planning."""

from __future__ import annotations

from pathlib import Path

import httpx
import pytest
from independent_validator import validate

from planner.engines import solve
from planner.pddl_text import read_pddl

DATA = Path(__file__).with_name("data") / "ipc"
PROBLEMS = sorted((p.parent, p) for p in DATA.glob("*/*.pddl") if p.name != "domain.pddl")


@pytest.mark.slow
@pytest.mark.parametrize(("folder", "problem"), PROBLEMS, ids=[f"{f.name}/{p.stem}" for f, p in PROBLEMS])
def test_service_solves_what_fast_downward_solves_and_plans_are_valid(
    module_client: httpx.Client, folder: Path, problem: Path
) -> None:
    domain = folder / "domain.pddl"
    body = {"kind": "pddl", "domain": domain.read_text(), "problem": problem.read_text()}
    answer = module_client.post("/v1/plans", json=body)
    assert answer.status_code == 200, answer.text
    served = answer.json()
    baseline = solve(read_pddl(body["domain"], body["problem"]), "fast-downward", 60.0)
    if baseline.solved:
        assert served["solved"], served["reason"]
    if served["solved"]:
        assert validate(domain, problem, served["plan"]) == ""
    else:
        assert served["plan"] == []


def test_independent_validator_rejects_broken_plans() -> None:
    folder = DATA / "gripper"
    problem = folder / "prob01.pddl"
    assert (
        validate(folder / "domain.pddl", problem, ["(move rooma roomb)"])
        == "the goal does not hold at the end"
    )
    assert "not applicable" in validate(folder / "domain.pddl", problem, ["(move roomb rooma)"])
    assert "no action" in validate(folder / "domain.pddl", problem, ["(fly rooma)"])
    assert "arguments" in validate(folder / "domain.pddl", problem, ["(move rooma)"])

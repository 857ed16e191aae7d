"""A sealed problem walks its kind once, and solves exactly as the problem it was."""

from __future__ import annotations

from pathlib import Path

import pytest
from unified_planning.model import Problem

from planner.engines import solve
from planner.pddl_text import read_pddl_files
from planner.sealed_problem import SealedProblem, sealed

GRIPPER = Path(__file__).parents[1] / "api" / "data" / "ipc" / "gripper"


def test_the_kind_is_walked_once_and_equals_the_unsealed_kind(monkeypatch: pytest.MonkeyPatch) -> None:
    plain = read_pddl_files(GRIPPER / "domain.pddl", GRIPPER / "prob01.pddl")
    expected = plain.kind
    problem = sealed(read_pddl_files(GRIPPER / "domain.pddl", GRIPPER / "prob01.pddl"))
    assert isinstance(problem, SealedProblem)
    walks = []
    factory = Problem._kind_factory

    def counted(self: Problem) -> object:
        walks.append(self)
        return factory(self)

    monkeypatch.setattr(Problem, "_kind_factory", counted)
    assert [problem.kind for _ in range(5)] == [expected] * 5
    assert len(walks) == 1


def test_a_sealed_problem_solves_to_the_same_validated_plan() -> None:
    plain = read_pddl_files(GRIPPER / "domain.pddl", GRIPPER / "prob01.pddl")
    twin = read_pddl_files(GRIPPER / "domain.pddl", GRIPPER / "prob01.pddl")
    first = solve(sealed(plain), "fast-downward", 30.0)
    assert first.solved
    # the unsealed twin, solved by the same call (which seals it too), gives the same plan
    assert solve(twin, "fast-downward", 30.0).plan == first.plan

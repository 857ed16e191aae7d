"""``unfasten bench``: every bench is registered, and the command module loads no bench machinery."""

import subprocess
import sys

import pytest
from typer.testing import CliRunner

from api.cli import app

runner = CliRunner()


def test_bench_group_lists_every_bench() -> None:
    result = runner.invoke(app, ["bench", "--help"])
    assert result.exit_code == 0, result.output
    for name in ("planner", "sim", "api", "skills", "safety"):
        assert name in result.output
    skills = runner.invoke(app, ["bench", "skills", "--help"])
    assert skills.exit_code == 0, skills.output
    for name in ("locate", "insert", "pack"):
        assert name in skills.output


@pytest.mark.parametrize("args", [["locate"], ["insert"], ["pack"], ["skills", "locate"], ["skills", "pack"]])
def test_skill_benches_answer_under_both_names(args: list[str]) -> None:
    result = runner.invoke(app, ["bench", *args, "--help"])
    assert result.exit_code == 0, result.output
    assert "--json" in result.output


def test_bench_commands_import_no_heavy_module() -> None:
    heavy = ("httpx", "unified_planning", "pybullet", "fastapi", "api.bench.report", "api.bench.sim")
    code = f"import sys, api.commands.bench; print([m for m in {heavy!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"

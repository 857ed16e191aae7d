"""``unfasten run`` and ``unfasten bench locate|insert|pack`` on tiny inputs (JSON shapes)."""

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from api.cli import app

runner = CliRunner()


@pytest.mark.slow
def test_run_json_summary_and_trace_file(tmp_path: Path) -> None:
    trace = tmp_path / "m10.json"
    result = runner.invoke(app, ["run", "m10_single", "--json", "--trace", str(trace)])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert set(summary) == {"fasteners", "removed", "handed_over", "replans", "sim_seconds", "wall_seconds"}
    (fastener,) = summary["fasteners"]
    assert set(fastener) == {"id", "kind", "size", "outcome", "steps", "sim_seconds", "reason"}
    assert summary["removed"] == 1 and fastener["outcome"] == "removed"
    assert json.loads(trace.read_text())["removed"] == 1
    assert trace.with_suffix(".html").exists()


def test_run_unknown_scenario_is_a_usage_error() -> None:
    result = runner.invoke(app, ["run", "pack61"])
    assert result.exit_code == 2
    assert "pack16" in result.output


@pytest.mark.bench
@pytest.mark.slow
@pytest.mark.parametrize(
    ("args", "keys"),
    [
        (["bench", "locate", "--n", "1", "--json"], {"screws", "configurations"}),
        (["bench", "insert", "--n", "1", "--json"], {"trials", "succeeded", "confusion", "probe_accuracy"}),
        (["bench", "pack", "--scenarios", "m10_seized", "--json"], {"scenarios", "kinds"}),
    ],
)
def test_bench_smoke(args: list[str], keys: set[str]) -> None:
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert keys <= set(report)

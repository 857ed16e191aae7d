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
    assert set(summary) == {
        "status", "scenario", "seed", "fasteners", "false_removals", "truth_misjudgments", "removed",
        "handed_over", "replans", "misjudgments", "disagreements", "sensing_actions", "sim_seconds",
        "wall_seconds",
    }
    assert summary["truth_misjudgments"] == 0 and summary["sensing_actions"] >= 1
    assert (summary["status"], summary["scenario"], summary["seed"]) == ("completed", "m10_single", 1)
    (fastener,) = summary["fasteners"]
    assert set(fastener) == {"id", "kind", "size", "outcome", "steps", "sim_seconds", "reason", "truth"}
    assert summary["removed"] == 1 and fastener["outcome"] == "removed"
    assert json.loads(trace.read_text())["removed"] == 1
    assert trace.with_suffix(".html").exists()


def test_run_unknown_scenario_is_a_usage_error() -> None:
    result = runner.invoke(app, ["run", "pack61"])
    assert result.exit_code == 2
    assert "did you mean 'pack16'" in result.output
    assert "pack16" in result.output


LOCATE_CONFIGS = {"detector only", "detector + Kalman", "detector + RANSAC", "detector + Kalman + RANSAC"}


@pytest.mark.bench
@pytest.mark.slow
@pytest.mark.parametrize(
    ("args", "metrics", "cases"),
    [
        (["bench", "locate", "--n", "1", "--json"], {"insert success", "planar error", "found"},
         LOCATE_CONFIGS),
        (["bench", "insert", "--n", "1", "--json"], {"succeeded", "probe decisions", "probe accuracy"},
         None),
        (["bench", "pack", "--scenarios", "m10_seized", "--json"],
         {"fasteners", "wrongly reported", "tool changes"}, {"seized", "m10_seized"}),
    ],
)
def test_bench_smoke(args: list[str], metrics: set[str], cases: set[str] | None) -> None:
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert set(report) == {"bench", "status", "seed", "trials", "rows"}
    assert report["bench"] == args[1] and report["trials"] == 1 and report["status"] in ("ok", "miss")
    assert metrics <= {r["metric"] for r in report["rows"]}
    # locate: every configuration; pack: every fault kind, and each scenario's tool changes
    if cases is not None:
        assert {r["case"] for r in report["rows"]} == cases
    assert all(r["status"] in ("ok", "miss", "info") for r in report["rows"])

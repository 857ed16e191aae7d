"""``unfasten bench campaign``: both throughputs and their ratio, one JSON object."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from api.cli import app

runner = CliRunner()


def test_the_scaling_bench_is_registered() -> None:
    result = runner.invoke(app, ["bench", "campaign", "--help"])
    assert result.exit_code == 0, result.output
    assert "--packs" in result.output


@pytest.mark.bench
@pytest.mark.slow
def test_the_scaling_bench_reports_both_throughputs_and_the_ratio() -> None:
    args = ["bench", "campaign", "--packs", "2", "--fasteners", "1-1", "--grounding", "geometric", "--json"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout.strip().splitlines()[-1])
    rows = {(r["metric"], r["case"]): r for r in report["rows"]}
    assert rows[("throughput", "1 worker(s)")]["value"] > 0
    assert rows[("throughput", "2 worker(s)")]["value"] > 0
    assert rows[("speed-up", "2 vs 1 worker(s)")]["target"] == 1.8

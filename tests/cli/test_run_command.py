"""``unfasten run --json`` on the simulator reports the truth beside each outcome and the false removals."""

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from api.cli import app


@pytest.mark.slow
def test_run_json_has_the_truth_beside_each_outcome(tmp_path: Path) -> None:
    result = CliRunner().invoke(app, ["run", "m10_single", "--json", "--trace", str(tmp_path / "t.json")])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert summary["false_removals"] == 0
    (s1,) = summary["fasteners"]
    assert s1["outcome"] == "removed"
    assert s1["truth"] == {"state": "in-bin", "fault": "none", "in_bin": True}

import json

import pytest
from typer.testing import CliRunner

from api.bench.bench_row import BenchRow
from api.bench.sim import build_rows, camera_rows
from api.cli import app


def test_rows_compare_with_their_targets() -> None:
    assert BenchRow("rtf", "x", 6.0, "×", 5.0, at_least=True).status == "ok"
    assert BenchRow("frame", "x", 60.0, "ms", 50.0).status == "miss"
    assert BenchRow("steps", "x", 1.0, "1/s").status == "info"


def test_build_and_camera_rows_cover_the_library() -> None:
    rows = build_rows()
    assert {r.case for r in rows} >= {"pack16", "m10_single"}
    assert all(r.value > 0 for r in rows)
    frames = camera_rows("m10_single", frames=1)
    assert [r.metric for r in frames] == ["RGB-D frame 320×240", "RGB-D frame 640×480"]


@pytest.mark.bench
def test_bench_sim_json_has_every_metric() -> None:
    result = CliRunner().invoke(app, ["bench", "sim", "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output.strip().splitlines()[-1])
    assert report["bench"] == "sim" and report["status"] in ("ok", "miss")
    metrics = {r["metric"] for r in report["rows"]}
    assert {"real-time factor (unfastening)", "RGB-D frame 320×240", "scene build"} <= metrics

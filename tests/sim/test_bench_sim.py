import json

import pytest
from typer.testing import CliRunner

from api.cli import app
from sim.speed_benchmark import BenchRow, build_rows, camera_rows


def test_rows_compare_with_their_targets() -> None:
    assert BenchRow("rtf", "x", 6.0, "×", 5.0, at_least=True).ok
    assert not BenchRow("frame", "x", 60.0, "ms", 50.0).ok
    assert BenchRow("steps", "x", 1.0, "1/s").ok is None


def test_build_and_camera_rows_cover_the_library() -> None:
    rows = build_rows()
    assert {r.scenario for r in rows} >= {"pack16", "m10_single"}
    assert all(r.value > 0 for r in rows)
    frames = camera_rows("m10_single", frames=1)
    assert [r.metric for r in frames] == ["RGB-D frame 320×240", "RGB-D frame 640×480"]


@pytest.mark.bench
def test_bench_sim_json_has_every_metric() -> None:
    result = CliRunner().invoke(app, ["bench", "sim", "--json"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.output.strip().splitlines()[-1])
    metrics = {r["metric"] for r in rows}
    assert {"real-time factor (unfastening)", "RGB-D frame 320×240", "scene build"} <= metrics

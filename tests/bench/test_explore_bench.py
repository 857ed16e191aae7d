"""``unfasten bench explore``: one seeded nut per size through the tactile path, judged by truth."""

import json
import math

import pytest
from typer.testing import CliRunner

from api.bench.explore import SIZES, nut_world
from api.cli import app
from primitives.perception.nut_contour import identify_nut

runner = CliRunner()
METRICS = {
    "explore success", "unfasten success", "size identified", "diameter error", "centre error",
    "explore time", "unfasten time",
}


@pytest.mark.bench
@pytest.mark.slow
def test_bench_explore_one_trial_per_size() -> None:
    result = runner.invoke(app, ["bench", "explore", "--trials", "1", "--seed", "3", "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert (report["bench"], report["seed"], report["trials"]) == ("explore", 3, 1)
    rows = {(r["metric"], r["case"]): r for r in report["rows"]}
    assert {m for m, _ in rows} == METRICS and {c for _, c in rows} == set(SIZES)
    for size in SIZES:
        assert rows[("size identified", size)]["value"] == 100.0
        assert rows[("diameter error", size)]["value"] <= 1.0
    # the paper measured M10–M20: no figure of it is claimed for the small sizes
    assert "not in the paper" in rows[("explore success", "M5")]["detail"]
    assert "paper 7/10" in rows[("explore success", "M10")]["detail"]


def test_nut_worlds_are_seeded_hand_tight_nuts() -> None:
    import numpy as np

    a, b = (nut_world("M16", np.random.default_rng(5), 0) for _ in range(2))
    assert a == b
    (nut,) = a.fasteners
    assert nut.kind == "nut" and nut.size == "M16" and nut.yaw_deg is not None
    assert nut.breakaway_torque is not None and nut.breakaway_torque <= 0.3


def test_identify_nut_names_the_nearest_iso_width_or_none() -> None:
    found = identify_nut(0.0301, 0.001)
    assert found is not None and found.name == "M20"
    assert identify_nut(0.0225, 0.001) is None  # between M14's 21 mm and M16's 24 mm
    exact = identify_nut(0.016, 0.0)
    assert exact is not None and math.isclose(exact.s, 0.016)

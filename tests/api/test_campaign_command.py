"""``unfasten campaign`` on the pool: truth beside outcome in the store, a rerun skips, bad input exits 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from api.campaign.results_store import open_store
from api.cli import app

runner = CliRunner()
TINY = ["m10_single", "m10_seized", "--seeds", "1", "--grounding", "geometric"]


@pytest.mark.slow  # two physics rollouts (make test-fast runs none)
def test_a_tiny_campaign_stores_truth_beside_outcome_and_a_rerun_skips_it(tmp_path: Path) -> None:
    url = f"sqlite:///{tmp_path / 'campaign.sqlite'}"
    args = ["campaign", *TINY, "--workers", "2", "--store", url, "--json"]
    first = runner.invoke(app, [*args, "--report", str(tmp_path / "report")])
    assert first.exit_code == 0, first.output
    summary = json.loads(first.stdout.strip().splitlines()[-1])
    assert summary["run"]["done"] == 2 and summary["headline"]["false_removals"] == 0
    assert (tmp_path / "report" / "index.html").exists() and (tmp_path / "report" / "REPORT.md").exists()
    rows = open_store(url).rows()
    assert {t.scenario: t.status for t in rows.tasks} == {"m10_single": "done", "m10_seized": "done"}
    assert all(t.worker and t.wall_seconds > 0 for t in rows.tasks)
    by_fault = {f.true_fault: f for f in rows.fasteners}
    sound, seized = by_fault["none"], by_fault["seized"]
    assert (sound.outcome, sound.in_bin, sound.truly_removed, sound.false_removal) == (
        "removed",
        True,
        True,
        False,
    )
    assert (seized.outcome, seized.in_bin, seized.truly_removed) == ("handed-over", False, False)
    assert seized.reason.startswith("seized") and seized.cycle_seconds > 0 and seized.steps > 0

    again = runner.invoke(app, args)
    assert again.exit_code == 0, again.output
    rerun = json.loads(again.stdout.strip().splitlines()[-1])["run"]
    assert (rerun["skipped"], rerun["done"]) == (2, 0)

    # the same packs and seeds after a learning round that promoted nothing: the same stored runs
    versus = runner.invoke(app, [*args, "--name", "after", "--baseline", "campaign"])
    assert versus.exit_code == 0, versus.output
    comparison = json.loads(versus.stdout.strip().splitlines()[-1])["comparison"]
    assert (comparison["pairs"], comparison["same_runs"], comparison["models_changed"]) == (2, 2, [])


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["m10_nosuch"], "unknown scenario"),
        (["m10_single", "--store", "nosuchdialect://x"], "not a database URL"),
        (["m10_single", "--grounding", "neurall"], "unknown grounding mode"),
        (["--generate", "1", "--pack-fasteners", "9-2"], "not a fastener range"),
        ([], "nothing to run"),
        (["--report", "r", "--baseline", "drift-before"], "unknown campaign"),
        (["--generate", "1", "--screw-sizes", "M5,M61"], "unknown ISO size 'M61'"),
        (["--generate", "1", "--nut-sizes", ","], "no ISO size"),
    ],
)
def test_bad_input_exits_2_before_any_run(tmp_path: Path, extra: list[str], message: str) -> None:
    result = runner.invoke(app, ["campaign", "--store", str(tmp_path / "c.sqlite"), *extra])
    assert result.exit_code == 2, result.output
    assert message in result.stderr


def test_an_unreachable_ray_cluster_exits_2_and_stores_nothing(tmp_path: Path) -> None:
    store = tmp_path / "c.sqlite"
    result = runner.invoke(app, ["campaign", *TINY, "--store", str(store), "--ray", "127.0.0.1:1"])
    assert result.exit_code == 2, result.output
    assert "cannot reach the Ray cluster" in result.stderr
    assert open_store(f"sqlite:///{store}").rows().tasks == ()


def test_the_command_module_loads_no_simulator_store_ray_or_plotly() -> None:
    import subprocess
    import sys

    heavy = ("pybullet", "torch", "sqlalchemy", "ray", "plotly", "api.campaign.runner")
    code = f"import sys, api.cli; print([m for m in {heavy!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_drift_makes_generated_packs_new_tasks_and_a_level_outside_0_to_1_exits_2(tmp_path: Path) -> None:
    from api.commands.campaign import _recipe, _tasks

    nominal = _tasks([], 2, 0, _recipe("4-8", 0.0, None, None), 1, 0, "geometric")
    drifted = _tasks([], 2, 0, _recipe("4-8", 0.5, None, None), 1, 0, "geometric")
    assert sorted(t.scenario_name for t in drifted) == ["gen-0-0000-drift0.5", "gen-0-0001-drift0.5"]
    assert not {t.key for t in nominal} & {t.key for t in drifted}
    result = runner.invoke(app, ["campaign", "--store", str(tmp_path / "c.sqlite"), "--generate", "1",
                                 "--drift", "1.5"])
    assert result.exit_code == 2, result.output
    assert "--drift" in result.stderr


def test_size_lists_become_the_generated_packs_sizes() -> None:
    from api.campaign.tasks import generated_scenarios
    from api.commands.campaign import _recipe

    recipe = _recipe("6-6", 0.0, "M16, M20,M24", "M5,M24")
    packs = generated_scenarios(3, 0, recipe)
    screws = {f.size for p in packs for f in p.fasteners if f.kind == "screw"}
    nuts = {f.size for p in packs for f in p.fasteners if f.kind == "nut"}
    assert screws <= {"M16", "M20", "M24"} and nuts <= {"M5", "M24"} and screws and nuts

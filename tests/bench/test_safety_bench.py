"""Smoke test of the safety bench on one pack and the hard contacts: the rows and what they say."""

import pytest

from api.bench.safety import HARD_CASES, MODES, run_safety_bench


@pytest.mark.bench
def test_safety_bench_bounds_hard_contacts_and_counts_both_modes() -> None:
    report = run_safety_bench(["m10_single"], generated=0, seed=0, hard=True)
    rows = {(r.metric, r.case): r for r in report.rows}
    for mode in MODES:
        assert rows["fasteners in the bin", mode].value == 1
    for case in HARD_CASES:
        guarded = rows["hard contact: peak / limit", f"{case.name} · guarded"]
        unguarded = rows["hard contact: peak / limit", f"{case.name} · unguarded"]
        assert unguarded.value > 5 * guarded.value  # the monitor, the drives and the speed clamp at work
        assert guarded.status == "ok"
    stop_rows = [r for r in report.rows if r.metric == "breach to stop, max" or "breach to stop" in r.metric]
    assert all(r.value <= 2.0 for r in stop_rows if "guarded" in r.case)
    assert (report.bench, report.seed, report.trials) == ("safety", 0, 2)

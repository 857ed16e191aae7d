"""Smoke test of the planner benchmark: it runs, and every plan it reports is valid and short."""

import pytest

from planner.planner_bench import BASELINE, run_benchmark


@pytest.mark.bench
def test_planner_bench_rows_are_valid_and_no_longer_than_the_baseline():
    rows = run_benchmark(sizes=(1, 4), engines=("pyperplan", "tamer"), baseline_samples=2)
    assert [(r.fasteners, r.engine) for r in rows] == [
        (1, "pyperplan"),
        (1, "tamer"),
        (1, BASELINE),
        (4, "pyperplan"),
        (4, "tamer"),
        (4, BASELINE),
    ]
    for row in rows:
        assert row.valid
        assert row.plan_length <= row.baseline_length
        assert row.median_ms > 0 and row.p95_ms >= row.median_ms

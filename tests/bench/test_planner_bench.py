"""Smoke test of the planner benchmark: it runs, and every plan it reports is valid and short."""

import pytest

from api.bench.planner import (
    BASELINE,
    LENGTH,
    MEDIAN,
    MEMORY,
    P95,
    VALID,
    WARM_MEDIAN,
    WARM_P95,
    case,
    run_planner_bench,
)


@pytest.mark.bench
def test_planner_bench_rows_are_valid_and_no_longer_than_the_baseline():
    report = run_planner_bench(sizes=(1, 4), engines=("pyperplan", "tamer"), baseline_samples=2)
    cases = list(dict.fromkeys(r.case for r in report.rows))
    assert cases == [
        case(1, "pyperplan"),
        case(1, "tamer"),
        case(1, BASELINE),
        case(4, "pyperplan"),
        case(4, "tamer"),
        case(4, BASELINE),
    ]
    row = {(r.case, r.metric): r for r in report.rows}
    baseline_length = {n: row[case(n, BASELINE), LENGTH].value for n in (1, 4)}
    for label in cases:
        n = int(label.split()[0])
        assert row[label, VALID].value == 1.0 and row[label, VALID].status == "ok"
        assert row[label, LENGTH].target == baseline_length[n]
        assert row[label, LENGTH].value <= baseline_length[n] and row[label, LENGTH].status == "ok"
        median, p95 = row[label, MEDIAN].value, row[label, P95].value
        assert median > 0 and p95 >= median
        if label != case(n, BASELINE):  # the decomposed engines: warm rows from the stored templates
            assert 0 < row[label, WARM_MEDIAN].value <= row[label, WARM_P95].value
            assert row[label, MEMORY].value > 0
    assert report.status == "ok"
    assert (report.bench, report.seed, report.trials) == ("planner", 7, 4)

"""Smoke test of the decision-replay bench: every golden trace re-decided the same, rows for both passes."""

import pytest

from api.bench.decision_replay import STEPS_PER_S, run_replay_bench
from api.golden import golden_traces


@pytest.mark.bench
def test_replay_bench_replays_every_golden_trace_the_same_cold_and_warm():
    report = run_replay_bench(passes=2)
    rows = {r.metric: r for r in report.rows}
    assert set(rows) == {"decision replay, cold", "decision replay, warm", "golden traces the same"}
    traces = len(golden_traces())
    assert rows["golden traces the same"].value == traces and rows["golden traces the same"].status == "ok"
    assert rows["decision replay, cold"].value > 0 and rows["decision replay, warm"].value > 0
    assert rows["decision replay, warm"].target == STEPS_PER_S and rows["decision replay, warm"].at_least
    assert report.trials == 2 * traces

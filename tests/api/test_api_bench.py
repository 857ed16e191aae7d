"""Smoke test of ``unfasten bench api``: it runs against a real server and every request succeeds."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from api.bench.api_pddl import BOMB_CASE, HEALTH_CASE, SMALL_CASE
from api.bench.api_service import (
    ERRORS,
    IN_PROCESS,
    OVERHEAD,
    P50,
    P99,
    REQUESTS,
    case,
    run_api_bench,
    state_request,
)
from api.cli import app


@pytest.mark.bench
def test_bench_rows_cover_every_size_and_concurrency() -> None:
    report = run_api_bench(clients=(1, 3), sizes=(4,), seconds=0.3, pddl=False)
    cases = list(dict.fromkeys(r.case for r in report.rows))
    assert cases == [case(4, 1), case(4, 3)]
    row = {(r.case, r.metric): r.value for r in report.rows}
    assert all(
        row[c, ERRORS] == 0 and row[c, REQUESTS] > 0 and row[c, P99] >= row[c, P50] > 0 for c in cases
    )
    assert all(row[c, OVERHEAD] == pytest.approx(row[c, P50] / row[c, IN_PROCESS]) for c in cases)


@pytest.mark.bench
def test_bench_command_prints_json() -> None:
    args = ["bench", "api", "--json", "--seconds", "0.5", "--clients", "1", "--sizes", "4"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["bench"] == "api" and report["status"] in ("ok", "miss")
    rows = {(r["case"], r["metric"]): r for r in report["rows"]}
    assert {c for c, _ in rows} == {case(4, 1), SMALL_CASE, BOMB_CASE, HEALTH_CASE}
    assert rows[SMALL_CASE, ERRORS]["value"] == 0 and rows[BOMB_CASE, ERRORS]["value"] == 0
    assert rows[case(4, 1), ERRORS]["value"] == 0 and rows[case(4, 1), ERRORS]["status"] == "ok"


def test_bench_states_have_the_asked_fastener_count() -> None:
    for size in (4, 16):
        body = state_request(size)
        assert len(body["state"]["fasteners"]) == size
        assert sum(kind == "nut" for kind in body["state"]["fasteners"].values()) == size // 4

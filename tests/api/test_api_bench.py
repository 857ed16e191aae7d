"""Smoke test of ``unfasten bench api``: it runs against a real server and every request succeeds."""

from __future__ import annotations

import json
import os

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
from api.bench.bench_database import bench_database
from api.cli import app
from domain.errors import BenchError

STORE_CASES = ("runs page (20) · SQLite · 8 clients", "run by id · SQLite · 8 clients")


@pytest.mark.bench
def test_bench_rows_cover_every_size_and_concurrency() -> None:
    report = run_api_bench(clients=(1, 3), sizes=(4,), seconds=0.3, pddl=False)
    cases = [c for c in dict.fromkeys(r.case for r in report.rows) if c not in STORE_CASES]
    assert cases == [case(4, 1), case(4, 3)]
    row = {(r.case, r.metric): r.value for r in report.rows}
    assert all(row[c, ERRORS] == 0 and row[c, REQUESTS] > 0 for c in STORE_CASES)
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
    assert {c for c, _ in rows} == {case(4, 1), SMALL_CASE, BOMB_CASE, HEALTH_CASE, *STORE_CASES}
    assert rows[SMALL_CASE, ERRORS]["value"] == 0 and rows[BOMB_CASE, ERRORS]["value"] == 0
    assert rows[case(4, 1), ERRORS]["value"] == 0 and rows[case(4, 1), ERRORS]["status"] == "ok"


def test_bench_states_have_the_asked_fastener_count() -> None:
    for size in (4, 16):
        body = state_request(size)
        assert len(body["state"]["fasteners"]) == size
        assert sum(kind == "nut" for kind in body["state"]["fasteners"].values()) == size // 4


@pytest.mark.bench
@pytest.mark.postgres
def test_the_store_rows_read_a_throw_away_postgres_database_with_two_server_processes() -> None:
    report = run_api_bench(clients=(2,), sizes=(4,), seconds=0.3, workers=2, pddl=False, database="postgres")
    assert "2 server processes, PostgreSQL store" in report.title
    row = {(r.case, r.metric): r.value for r in report.rows}
    for label in ("runs page (20)", "run by id"):
        key = f"{label} · PostgreSQL · 8 clients"
        assert row[key, ERRORS] == 0 and row[key, REQUESTS] > 0
    assert row[case(4, 2), ERRORS] == 0


def test_a_bench_database_is_thrown_away_and_an_unknown_kind_is_named() -> None:
    with bench_database("sqlite") as url:
        assert url.startswith("sqlite:///")
        folder = url.removeprefix("sqlite:///").rsplit("/", 1)[0]
    assert not os.path.exists(folder)
    with pytest.raises(BenchError, match="say sqlite, postgres or a postgresql URL"):
        with bench_database("mysql://x"):
            pass

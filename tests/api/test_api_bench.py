"""Smoke test of ``unfasten bench api``: it runs against a real server and every request succeeds."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from api.api_bench import run_api_bench, state_request
from api.cli import app


@pytest.mark.bench
def test_bench_rows_cover_every_size_and_concurrency() -> None:
    rows = run_api_bench(clients=(1, 3), sizes=(4,), seconds=0.3)
    assert [(r.fasteners, r.clients) for r in rows] == [(4, 1), (4, 3)]
    assert all(r.errors == 0 and r.requests > 0 and r.p99_ms >= r.p50_ms > 0 for r in rows)
    assert all(r.overhead == pytest.approx(r.p50_ms / r.in_process_p50_ms) for r in rows)


@pytest.mark.bench
def test_bench_command_prints_json() -> None:
    args = ["bench", "api", "--json", "--seconds", "0.5", "--clients", "1", "--sizes", "4"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    rows = json.loads(result.output)
    assert rows[0]["fasteners"] == 4 and rows[0]["errors"] == 0


def test_bench_states_have_the_asked_fastener_count() -> None:
    for size in (4, 16):
        body = state_request(size)
        assert len(body["state"]["fasteners"]) == size
        assert sum(kind == "nut" for kind in body["state"]["fasteners"].values()) == size // 4

"""PDDL solves in worker processes: bombs are killed at their deadline, the service keeps answering.

The bomb (``data/bomb-*.pddl``) has an action of six parameters over 40 objects; pyperplan's
compilation grounds it and never finishes. The small problem is one screw of the disassembly
domain, which every engine solves in well under a second.
"""

from __future__ import annotations

import concurrent.futures
import time
from collections.abc import Callable
from pathlib import Path

import httpx
import pytest

from api.bench.api_pddl import bomb_request, small_pddl_request
from api.plan_jobs import plan_files_job
from api.solve_pool import SolvePool, run_isolated
from domain.errors import PddlError, PlanningLimitError
from domain.ground_action import GroundAction
from planner.engines import validate
from planner.pddl_text import read_pddl

PLAN = ["(locate s1)", "(mate nut-runner s1)", "(insert s1)", "(unfasten s1)", "(deposit s1)"]


def assert_limit(response: httpx.Response, phase: str) -> None:
    assert response.status_code == 422, response.text
    body = response.json()
    assert body["type"].endswith("/planning-limit") and body["limit"] == "time"
    assert body["phase"] == phase and f"while {phase}" in body["detail"]


def test_a_bomb_is_stopped_at_its_deadline_and_the_next_request_is_served(
    make_client: Callable[..., httpx.Client],
) -> None:
    client = make_client(planner_workers=1, planner_deadline_margin=0.5)
    start = time.monotonic()
    assert_limit(client.post("/v1/plans", json=bomb_request(1.0)), "grounding")
    # a cold worker starts in seconds; the bomb itself is held to 1 s + 0.5 s
    assert time.monotonic() - start < 60
    after = client.post("/v1/plans", json=small_pddl_request())
    assert after.status_code == 200 and after.json()["plan"] == PLAN


def test_healthz_answers_and_a_full_queue_is_503_while_every_worker_is_busy(
    make_client: Callable[..., httpx.Client],
) -> None:
    client = make_client(planner_workers=1, planner_queue=0, planner_deadline_margin=0.5)
    assert client.post("/v1/plans", json=small_pddl_request()).status_code == 200  # warm the worker
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        bomb = pool.submit(client.post, "/v1/plans", json=bomb_request(4.0))
        time.sleep(1.0)
        latencies = []
        for _ in range(10):
            started = time.perf_counter()
            assert client.get("/healthz").status_code == 200
            latencies.append(time.perf_counter() - started)
        refused = client.post("/v1/plans", json=small_pddl_request())
        assert refused.status_code == 503, refused.text
        assert refused.json()["type"].endswith("/planner-busy") and refused.headers["Retry-After"]
        assert_limit(bomb.result(timeout=60), "grounding")
    assert max(latencies) < 0.5, latencies  # 50 ms on an idle machine; this one is shared


def test_a_client_that_disconnects_cancels_its_solve(client: httpx.Client, solve_pool: SolvePool) -> None:
    assert client.post("/v1/plans", json=small_pddl_request()).status_code == 200  # workers warm
    replaced = solve_pool.replaced
    with pytest.raises(httpx.ReadTimeout):
        client.post("/v1/plans", json=bomb_request(60.0), timeout=2.0)
    deadline = time.monotonic() + 10
    while solve_pool.replaced == replaced and time.monotonic() < deadline:
        time.sleep(0.1)
    assert solve_pool.replaced == replaced + 1  # killed long before its 60 s limit
    assert client.post("/v1/plans", json=small_pddl_request()).json()["plan"] == PLAN


@pytest.mark.parametrize("engine", ["fast-downward", "pyperplan", "tamer"])
def test_eight_concurrent_clients_get_valid_plans_and_no_errors(client: httpx.Client, engine: str) -> None:
    body = small_pddl_request(engine)
    with concurrent.futures.ThreadPoolExecutor(8) as pool:
        answers = list(pool.map(lambda _: client.post("/v1/plans", json=body), range(16)))
    assert [a.status_code for a in answers] == [200] * 16, [a.text for a in answers if a.status_code != 200]
    problem = read_pddl(body["domain"], body["problem"])
    for answer in answers:
        plan = answer.json()["plan"]
        assert validate(problem, [GroundAction.parse(a) for a in plan]) == ""


def test_fast_downward_solves_in_one_folder_do_not_share_files(
    make_client: Callable[..., httpx.Client], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = tmp_path / "cwd"
    folder.mkdir()
    monkeypatch.chdir(folder)  # the service's process and the workers it starts all work here
    client = make_client(planner_workers=2, planner_queue=8)
    body = small_pddl_request("fast-downward")
    with concurrent.futures.ThreadPoolExecutor(8) as pool:
        answers = list(pool.map(lambda _: client.post("/v1/plans", json=body), range(8)))
    assert [a.json()["plan"] for a in answers] == [PLAN] * 8
    assert not list(folder.iterdir())  # no output.sas, no sas_plan


def test_the_answer_has_the_plan_in_ipc_format(client: httpx.Client) -> None:
    body = client.post("/v1/plans", json=small_pddl_request()).json()
    assert body["plan_text"] == "\n".join(PLAN) + "\n; cost = 5 (unit cost)\n"


def test_a_bomb_under_a_small_memory_cap_stops_at_the_cap() -> None:
    data = Path(__file__).with_name("data")
    job = (plan_files_job, data / "bomb-domain.pddl", data / "bomb-problem.pddl", "pyperplan", 50.0)
    with pytest.raises(PlanningLimitError) as info:
        run_isolated(60.0, 700, *job)  # a worker holds ~400 MB of address space before it grounds
    assert info.value.limit == "memory" and info.value.phase == "grounding"
    assert str(info.value) == "memory limit reached while grounding"


def test_a_job_error_crosses_the_pipe_with_its_fields(tmp_path: Path) -> None:
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (problem p) (:domain d)")
    domain = tmp_path / "domain.pddl"
    domain.write_text(small_pddl_request()["domain"])
    with pytest.raises(PddlError) as info:
        run_isolated(60.0, None, plan_files_job, domain, bad, "pyperplan", 5.0)
    assert info.value.source == str(bad) and info.value.line == 1

"""The plan service's edges over HTTP: bodies in the planutils form, engine compile errors, action
costs, unreachable states explained, rate limits, protected reads and bounded error bodies."""

from __future__ import annotations

from collections.abc import Callable

import httpx
import pytest
from pydantic import ValidationError
from test_plans import DOMAIN_TEXT, ONE_SCREW, assert_problem

from api.settings import Settings

# the classic IPC action-cost shape (tests/planner/test_action_costs.py has the engine-level cases)
TRAVEL = """(define (domain travel) (:requirements :strips :typing :action-costs)
 (:types place)
 (:predicates (at ?x - place) (road ?a ?b - place))
 (:functions (travel-cost ?a ?b - place) (total-cost))
 (:action move :parameters (?a ?b - place) :precondition (and (at ?a) (road ?a ?b))
   :effect (and (not (at ?a)) (at ?b) (increase (total-cost) (travel-cost ?a ?b)))))"""
COSTS = {("f1", "f2"): 13, ("f2", "f3"): 1, ("f1", "f3"): 20}
QUANTIFIED_WHEN = """(define (domain d) (:requirements :strips :typing :conditional-effects)
 (:types obj) (:predicates (p ?x - obj) (q ?x - obj) (go))
 (:action a :parameters () :precondition (go) :effect (forall (?x - obj) (when (p ?x) (q ?x)))))"""
QUANTIFIED_PROBLEM = """(define (problem pr) (:domain d) (:objects o1 o2 - obj)
 (:init (go) (p o1) (p o2)) (:goal (and (q o1) (q o2))))"""


def trip(metric: str = "(:metric minimize (total-cost))") -> str:
    roads = " ".join(f"(road {a} {b})" for a, b in COSTS)
    values = " ".join(f"(= (travel-cost {a} {b}) {c})" for (a, b), c in COSTS.items())
    return f"""(define (problem trip) (:domain travel) (:objects f1 f2 f3 - place)
 (:init (at f1) {roads} {values} (= (total-cost) 0)) (:goal (at f3)) {metric})"""


def test_a_planutils_body_without_kind_is_pddl(client: httpx.Client) -> None:
    answer = client.post("/v1/plans", json={"domain": DOMAIN_TEXT, "problem": ONE_SCREW})
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["solved"] and body["plan_text"].endswith("; cost = 5 (unit cost)\n") and body["cost"] == 5


def test_a_body_that_is_neither_kind_says_what_is_expected(client: httpx.Client) -> None:
    body = assert_problem(client.post("/v1/plans", json={"facts": []}), 422, "invalid-request")
    assert "kind 'pddl' (or domain and problem)" in str(body["errors"])
    assert_problem(client.post("/v1/plans", json={"kind": "nope", "domain": "d"}), 422, "invalid-request")


def test_the_smallest_state_request_says_no_tool_is_mounted(client: httpx.Client) -> None:
    answer = client.post("/v1/plans", json={"kind": "state", "state": {"fasteners": {"s1": "screw"}}})
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert not body["solved"] and body["plan"] == []
    unreachable = body["unreachable"]
    assert unreachable["goals"] == ["(done s1)"] and unreachable["goals_total"] == 1
    assert set(unreachable["missing"]) == {"(mounted nut-runner)", "(hand-empty)", "(tool-idle)"}
    assert "no tool is mounted" in unreachable["hints"] and "no tool is mounted" in body["reason"]


def test_a_solved_state_has_no_unreachable_part(client: httpx.Client) -> None:
    facts = ["(mounted nut-runner)", "(hand-empty)", "(tool-idle)"]
    body = client.post("/v1/plans", json={"state": {"fasteners": {"s1": "screw"}, "facts": facts}}).json()
    assert body["solved"] and body["unreachable"] is None and body["cost"] == len(body["plan"])


def test_an_engine_compile_error_is_a_422_naming_the_feature(client: httpx.Client) -> None:
    request = {"domain": QUANTIFIED_WHEN, "problem": QUANTIFIED_PROBLEM, "options": {"engine": "pyperplan"}}
    body = assert_problem(client.post("/v1/plans", json=request), 422, "unsupported-pddl")
    assert body["requirement"] == "conditional effects" and "unbounded variables" in str(body["detail"])
    solved = client.post("/v1/plans", json={**request, "options": {"engine": "auto"}}).json()
    assert solved["solved"] and solved["engine"] == "fast-downward"


def test_numeric_action_costs_are_planned_and_costed(client: httpx.Client) -> None:
    answer = client.post("/v1/plans", json={"domain": TRAVEL, "problem": trip()})
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["solved"] and body["engine"] == "fast-downward"
    expected = sum(COSTS[tuple(step.strip("()").split()[1:])] for step in body["plan"])  # type: ignore[index]
    assert body["cost"] == expected
    assert body["plan_text"].endswith(f"; cost = {expected} (general cost)\n")
    assert body["explanation"]["goals_reached"]


def test_a_compound_total_time_metric_is_an_unsupported_feature(client: httpx.Client) -> None:
    metric = "(:metric minimize (+ (* 2 (total-time)) (total-cost)))"
    answer = client.post("/v1/plans", json={"domain": TRAVEL, "problem": trip(metric=metric)})
    body = assert_problem(answer, 422, "unsupported-pddl")
    assert body["requirement"] == "total-time metric"


def test_an_error_field_never_grows_with_the_input(client: httpx.Client) -> None:
    name = "z" * 400_000  # an undeclared predicate: the reader's message quotes it whole
    locate = "(and (tool-idle) (not (located ?f))"
    domain = DOMAIN_TEXT.replace(locate, locate.replace("(tool-idle)", f"({name})"), 1)
    assert name in domain
    answer = client.post("/v1/plans", json={"domain": domain, "problem": ONE_SCREW})
    assert answer.status_code == 422 and len(answer.content) < 5_000, len(answer.content)


def test_plan_requests_above_the_rate_get_429_with_retry_after(
    make_client: Callable[..., httpx.Client],
) -> None:
    client = make_client(plan_rate_limit=0.5, plan_rate_burst=2)
    body = {"state": {"fasteners": {"s1": "screw"}, "facts": ["(mounted nut-runner)", "(hand-empty)"]}}
    assert [client.post("/v1/plans", json=body).status_code for _ in range(2)] == [200, 200]
    refused = client.post("/v1/plans", json=body)
    problem = assert_problem(refused, 429, "rate-limited")
    assert int(refused.headers["retry-after"]) >= 1 and float(str(problem["retry_after"])) > 0
    assert client.get("/v1/runs").status_code == 200  # only plan requests are limited


def test_without_a_rate_every_plan_request_is_served(make_client: Callable[..., httpx.Client]) -> None:
    client = make_client(plan_rate_limit=0, plan_rate_burst=1)
    body = {"state": {"fasteners": {"s1": "screw"}}}
    assert {client.post("/v1/plans", json=body).status_code for _ in range(5)} == {200}


READS = [
    "/v1/runs",
    "/v1/runs/r1",
    "/v1/runs/r1/events",
    "/v1/runs/r1/trace",
    "/v1/runs/r1/telemetry",
    "/v1/runs/r1/telemetry/0/frame",
    "/viewer/r1",
]


@pytest.mark.parametrize("path", READS)
def test_protected_reads_need_the_key(make_client: Callable[..., httpx.Client], path: str) -> None:
    client = make_client(api_key="sesame", protect_reads=True)
    assert_problem(client.get(path), 401, "unauthorized")
    assert client.get(path, headers={"X-API-Key": "sesame"}).status_code in (200, 404)


def test_health_and_docs_stay_open_when_reads_are_protected(make_client: Callable[..., httpx.Client]) -> None:
    client = make_client(api_key="sesame", protect_reads=True)
    assert client.get("/healthz").status_code == 200
    assert client.get("/openapi.json").status_code == 200


def test_protecting_reads_needs_a_key() -> None:
    with pytest.raises(ValidationError, match="UNFASTEN_API_KEY"):
        Settings(protect_reads=True, database_url="sqlite://")


def test_a_500_says_the_connection_closes(client: httpx.Client, monkeypatch: pytest.MonkeyPatch) -> None:
    import api.plan_service

    def explode(*args: object) -> None:
        raise RuntimeError("internal")

    monkeypatch.setattr(api.plan_service, "explain_strips", explode)
    facts = ["(mounted nut-runner)", "(hand-empty)", "(tool-idle)"]
    answer = client.post("/v1/plans", json={"state": {"fasteners": {"s1": "screw"}, "facts": facts}})
    assert_problem(answer, 500, "internal")
    assert answer.headers["connection"] == "close"
    assert client.get("/healthz").status_code == 200  # the client simply opens a new connection

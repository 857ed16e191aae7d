"""POST /v1/plans over HTTP: validated plans with explanations, and faults as problem details."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import httpx
import pytest

from domain.ground_action import GroundAction
from domain.state import Fact
from domain.tool_rack import DEFAULT_TOOL
from planner.problem_builder import DomainModel

DOMAIN_TEXT = (Path(__file__).parents[2] / "domain" / "disassembly.pddl").read_text()
ONE_SCREW = (
    "(define (problem one) (:domain unfasten-disassembly) (:objects s1 - fastener)"
    " (:init (is-screw s1) (turns nut-runner s1) (mounted nut-runner) (hand-empty) (tool-idle))"
    " (:goal (done s1)))"
)
TOY_DOMAIN = """(define (domain toy) (:requirements :strips :typing :negative-preconditions :equality
  :conditional-effects :disjunctive-preconditions :universal-preconditions)
 (:types place)
 (:predicates (at ?p - place) (link ?a ?b - place) (visited ?p - place))
 (:action go :parameters (?a ?b - place)
  :precondition (and (at ?a) (not (= ?a ?b)) (or (link ?a ?b) (link ?b ?a)))
  :effect (and (not (at ?a)) (at ?b) (when (not (visited ?b)) (visited ?b)))))"""
TOY_PROBLEM = """(define (problem p) (:domain toy) (:objects a b c - place)
 (:init (at a) (link a b) (link c b))
 (:goal (and (visited c) (forall (?p - place) (or (at ?p) (not (at ?p)))))))"""
UNSOLVABLE = TOY_PROBLEM.replace("(link c b)", "")
STATE_TOOL_FACTS = ["(mounted nut-runner)", "(hand-empty)", "(tool-idle)"]


def state_body(**state: object) -> dict[str, object]:
    return {"kind": "state", "state": {"facts": STATE_TOOL_FACTS, **state}}


def assert_problem(response: httpx.Response, status: int, slug: str) -> dict[str, object]:
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith("application/problem+json")
    body = response.json()
    assert body["status"] == status and str(body["type"]).endswith("/" + slug)
    assert "Traceback" not in response.text and 'File "' not in response.text
    return dict(body)


def test_state_plan_is_validated_and_explained(client: httpx.Client) -> None:
    fasteners = {"s1": "screw", "n2": "nut", "s3": "screw"}
    response = client.post("/v1/plans", json=state_body(fasteners=fasteners))
    assert response.status_code == 200, response.text
    body = response.json()
    assert body["solved"] and body["status"] == "solved_satisficing" and body["plan"]
    model = DomainModel()
    facts = frozenset(Fact.parse(f) for f in STATE_TOOL_FACTS) | {
        Fact(f"is-{kind}", (fid,)) for fid, kind in fasteners.items()
    }
    # a state without turns facts: the service gives each fastener its kind's standard tool
    facts |= {Fact("turns", (DEFAULT_TOOL[kind], fid)) for fid, kind in fasteners.items()}
    goal = [Fact("done", (f,)) for f in fasteners]
    model.strips.check(facts, [GroundAction.parse(a) for a in body["plan"]], goal)  # independent re-check
    explanation = body["explanation"]
    assert explanation["goals_reached"] and len(explanation["steps"]) == len(body["plan"])
    assert all(c["holds"] for s in explanation["steps"] for c in s["preconditions"])
    served = {g for s in explanation["steps"] for g in s["serves"]}
    assert served == {"(done s1)", "(done n2)", "(done s3)"}
    assert body["timings"]["total"] >= body["timings"]["plan"] >= 0


def test_state_beliefs_below_threshold_are_sensed_first(client: httpx.Client) -> None:
    facts = [*STATE_TOOL_FACTS, {"fact": "(located s1)", "confidence": 0.4}]
    response = client.post(
        "/v1/plans", json={"kind": "state", "state": {"fasteners": {"s1": "screw"}, "facts": facts}}
    )
    assert response.status_code == 200
    assert response.json()["plan"][0] == "(locate s1)"


def test_state_with_a_non_done_goal_is_planned_in_one_call(client: httpx.Client) -> None:
    body = {**state_body(fasteners={"s1": "screw"}), "goal": ["(located s1)"]}
    response = client.post("/v1/plans", json=body)
    assert response.status_code == 200 and response.json()["plan"] == ["(locate s1)"]


def test_pddl_plan_auto_picks_fast_downward_and_validates(client: httpx.Client) -> None:
    response = client.post("/v1/plans", json={"kind": "pddl", "domain": DOMAIN_TEXT, "problem": ONE_SCREW})
    assert response.status_code == 200, response.text
    body = response.json()
    assert body["engine"] == "fast-downward" and body["solved"]
    assert body["plan"][-1] == "(deposit s1)" and body["validated_by"].startswith("unified-planning")
    assert body["explanation"]["steps"][-1]["achieves"] == ["(done s1)"]


@pytest.mark.parametrize("engine", ["fast-downward", "pyperplan", "tamer"])
def test_adl_pddl_is_compiled_for_each_engine(client: httpx.Client, engine: str) -> None:
    body = {"kind": "pddl", "domain": TOY_DOMAIN, "problem": TOY_PROBLEM, "options": {"engine": engine}}
    response = client.post("/v1/plans", json=body)
    assert response.status_code == 200, response.text
    result = response.json()
    assert result["solved"] and result["engine"] == engine
    assert result["plan"] == ["(go a b)", "(go b c)"]
    assert result["explanation"]["goals_reached"]


COST_DOMAIN = """(define (domain c) (:requirements :strips :typing :action-costs)
 (:types p) (:predicates (at ?x - p) (link ?a ?b - p)) (:functions (total-cost) - number)
 (:action go :parameters (?a ?b - p) :precondition (and (at ?a) (link ?a ?b))
  :effect (and (not (at ?a)) (at ?b) (increase (total-cost) 1))))"""
COST_PROBLEM = """(define (problem q) (:domain c) (:objects a b c - p)
 (:init (at a) (link a b) (link b c) (= (total-cost) 0)) (:goal (at c)) (:metric minimize (total-cost)))"""
NUMERIC_DOMAIN = """(define (domain n) (:requirements :strips :numeric-fluents)
 (:predicates (done)) (:functions (fuel))
 (:action burn :parameters () :precondition (> (fuel) 2) :effect (and (decrease (fuel) 3) (done))))"""
NUMERIC_PROBLEM = "(define (problem m) (:domain n) (:init (= (fuel) 5)) (:goal (done)))"


@pytest.mark.parametrize(
    ("domain", "problem", "engine", "plan"),
    [
        (COST_DOMAIN, COST_PROBLEM, "fast-downward", ["(go a b)", "(go b c)"]),
        (NUMERIC_DOMAIN, NUMERIC_PROBLEM, "tamer", ["(burn)"]),
    ],
    ids=["action-costs", "numeric-falls-back-to-tamer"],
)
def test_auto_engine_choice(
    client: httpx.Client, domain: str, problem: str, engine: str, plan: list[str]
) -> None:
    response = client.post("/v1/plans", json={"kind": "pddl", "domain": domain, "problem": problem})
    assert response.status_code == 200, response.text
    assert (response.json()["engine"], response.json()["plan"]) == (engine, plan)


def test_numeric_pddl_for_an_engine_without_numbers_names_the_feature(client: httpx.Client) -> None:
    body = {
        "kind": "pddl",
        "domain": NUMERIC_DOMAIN,
        "problem": NUMERIC_PROBLEM,
        "options": {"engine": "pyperplan"},
    }
    problem = assert_problem(client.post("/v1/plans", json=body), 422, "unsupported-pddl")
    assert "NUMERIC" in str(problem["requirement"]).upper()


def test_unsolvable_pddl_returns_no_plan(client: httpx.Client) -> None:
    response = client.post("/v1/plans", json={"kind": "pddl", "domain": TOY_DOMAIN, "problem": UNSOLVABLE})
    assert response.status_code == 200
    body = response.json()
    assert not body["solved"] and body["plan"] == [] and body["explanation"] is None
    assert body["status"].startswith("unsolvable")


def test_malformed_pddl_names_line_column_and_expectation(client: httpx.Client) -> None:
    response = client.post(
        "/v1/plans", json={"kind": "pddl", "domain": DOMAIN_TEXT[:-2], "problem": ONE_SCREW}
    )
    body = assert_problem(response, 422, "pddl-syntax")
    assert (
        body["source"] == "domain.pddl" and isinstance(body["line"], int) and isinstance(body["column"], int)
    )
    assert "expected" in str(body["expected"])


def test_derived_predicates_are_named(client: httpx.Client) -> None:
    domain = TOY_DOMAIN.replace("(:action go", "(:derived (visited ?p - place) (at ?p))\n (:action go")
    response = client.post("/v1/plans", json={"kind": "pddl", "domain": domain, "problem": TOY_PROBLEM})
    assert assert_problem(response, 422, "unsupported-pddl")["requirement"] == ":derived-predicates"


def test_unknown_predicate_in_state_suggests_a_name(client: httpx.Client) -> None:
    response = client.post("/v1/plans", json=state_body(fasteners={"s1": "screw"}, facts=["(locatd s1)"]))
    body = assert_problem(response, 422, "unknown-name")
    assert "located" in str(body["detail"])


@pytest.mark.parametrize(
    ("facts", "says"),
    [(["(located s1 s1)"], "takes 1 arguments"), (["(located s9)"], "unknown objects: s9")],
)
def test_bad_facts_are_refused(client: httpx.Client, facts: list[str], says: str) -> None:
    response = client.post("/v1/plans", json=state_body(fasteners={"s1": "screw"}, facts=facts))
    assert says in str(assert_problem(response, 422, "invalid-state")["detail"])


def test_schema_violations_are_problem_details(client: httpx.Client) -> None:
    response = client.post("/v1/plans", json={"kind": "state", "state": {"fasteners": {}}})
    body = assert_problem(response, 422, "invalid-request")
    assert body["errors"]
    assert_problem(client.post("/v1/plans", json={"kind": "pddl"}), 422, "invalid-request")
    assert_problem(
        client.post("/v1/plans", content=b"{not json", headers={"content-type": "application/json"}),
        422,
        "invalid-request",
    )


def test_unknown_path_is_a_problem_detail(client: httpx.Client) -> None:
    assert_problem(client.get("/v1/nothing"), 404, "http")


def test_body_over_the_cap_is_refused(make_client: Callable[..., httpx.Client]) -> None:
    client = make_client(max_request_bytes=2000)
    body = {"kind": "pddl", "domain": DOMAIN_TEXT, "problem": ONE_SCREW}
    assert_problem(client.post("/v1/plans", json=body), 413, "too-large")

    def chunks():  # type: ignore[no-untyped-def]
        yield b'{"kind": "pddl", "domain": "'
        for _ in range(10):
            yield b"x" * 500
        yield b'", "problem": "p"}'

    streamed = client.post("/v1/plans", content=chunks(), headers={"content-type": "application/json"})
    assert_problem(streamed, 413, "too-large")


def test_api_key_is_required_on_mutating_endpoints(make_client: Callable[..., httpx.Client]) -> None:
    client = make_client(api_key="sesame")
    body = state_body(fasteners={"s1": "screw"})
    denied = client.post("/v1/plans", json=body)
    assert_problem(denied, 401, "unauthorized")
    assert "sesame" not in denied.text
    assert_problem(client.post("/v1/plans", json=body, headers={"X-API-Key": "wrong"}), 401, "unauthorized")
    assert client.post("/v1/plans", json=body, headers={"X-API-Key": "sesame"}).status_code == 200
    assert client.get("/v1/runs").status_code == 200  # reading needs no key


def test_planner_time_is_capped(make_client: Callable[..., httpx.Client]) -> None:
    client = make_client(planner_time_limit=0.001)
    body = {"kind": "pddl", "domain": DOMAIN_TEXT, "problem": ONE_SCREW, "options": {"engine": "pyperplan"}}
    response = client.post("/v1/plans", json=body)
    assert response.status_code == 200
    result = response.json()
    assert result["status"] == "timeout" and not result["solved"] and result["plan"] == []


def test_openapi_documents_problem_details(client: httpx.Client) -> None:
    spec = client.get("/openapi.json").json()
    responses = spec["paths"]["/v1/plans"]["post"]["responses"]
    assert "application/problem+json" in responses["422"]["content"]
    assert client.get("/docs").status_code == 200


def test_unexpected_faults_answer_500_without_internals(
    client: httpx.Client, monkeypatch: pytest.MonkeyPatch
) -> None:
    import api.plan_service

    def explode(*args: object) -> None:
        raise RuntimeError("secret internals at /srv/unfasten")

    # the state path plans in the service's own process, where the patch reaches
    monkeypatch.setattr(api.plan_service, "explain_strips", explode)
    response = client.post("/v1/plans", json=state_body(fasteners={"s1": "screw"}))
    body = assert_problem(response, 500, "internal")
    assert "secret" not in response.text and "/srv" not in response.text
    assert body["detail"] == "the service failed; the fault is logged"

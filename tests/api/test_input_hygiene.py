"""Hostile input answers 4xx with a bounded body on every store: NULs, long names, event ids.

PostgreSQL refuses NUL in text and has a 200-character scenario name column; SQLite accepts
both, so each case runs on both stores (``database_url``).
"""

from __future__ import annotations

from collections.abc import Callable

import httpx
import pytest
from test_runs import scenario_text


@pytest.fixture
def store_client(make_client: Callable[..., httpx.Client], database_url: str) -> httpx.Client:
    return make_client(database_url=database_url)


def assert_refused(response: httpx.Response, status: int = 422) -> dict[str, object]:
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith("application/problem+json")
    assert len(response.content) < 5_000 and "Traceback" not in response.text
    return dict(response.json())


NUL_PATHS = ["/v1/runs/a%00b", "/v1/runs/a%00b/events", "/v1/runs?scenario=a%00b", "/v1/runs?status=%00"]


@pytest.mark.parametrize("path", [*NUL_PATHS, "/viewer/%00"])
def test_nul_in_path_or_query_is_422(store_client: httpx.Client, path: str) -> None:
    assert_refused(store_client.get(path))


def test_nul_in_a_scenario_is_422(store_client: httpx.Client) -> None:
    text = scenario_text(1).replace("inline-pack", "inline\x00pack")
    body = assert_refused(store_client.post("/v1/runs", json={"scenario_text": text}))
    assert "NUL" in str(body["errors"])


def test_a_scenario_name_longer_than_the_store_keeps_is_422(store_client: httpx.Client) -> None:
    body = assert_refused(store_client.post("/v1/runs", json={"scenario_text": scenario_text(1, "n" * 5000)}))
    assert body["type"] == "https://unfasten.dev/problems/invalid-scenario" and body["field"] == "name"


@pytest.mark.parametrize("event_id", ["abc", "-1", "2147483648", "9223372036854775808", "1" * 40])
def test_a_bad_last_event_id_is_422(store_client: httpx.Client, event_id: str) -> None:
    run_id = store_client.post("/v1/runs", json={"scenario": "m10_single"}).json()["id"]
    assert_refused(store_client.get(f"/v1/runs/{run_id}/events", headers={"Last-Event-ID": event_id}))


def test_error_bodies_stay_small_whatever_the_input(client: httpx.Client) -> None:
    huge = "x" * 480_000
    unknown = client.post("/v1/runs", json={"scenario": "a" * 100 + "b"})
    assert_refused(unknown)
    bad_key = client.post("/v1/plans", json={"kind": "state", "state": {"fasteners": {huge: "screw"}}})
    assert_refused(bad_key)
    bad_pddl = {"kind": "pddl", "domain": "(define (domain " + huge, "problem": "(define"}
    assert_refused(client.post("/v1/plans", json=bad_pddl))
    nul_pddl = {"kind": "pddl", "domain": "(define (domain d\x00))", "problem": "(define)"}
    assert "NUL" in str(assert_refused(client.post("/v1/plans", json=nul_pddl))["errors"])


def test_html_pages_carry_a_csp_and_every_answer_nosniff(client: httpx.Client) -> None:
    page = client.get("/docs")
    assert page.headers["content-type"].startswith("text/html")
    assert "default-src 'self'" in page.headers["content-security-policy"]
    assert page.headers["x-content-type-options"] == "nosniff"
    assert page.headers["x-frame-options"] == "DENY"
    answer = client.get("/healthz")
    assert answer.headers["x-content-type-options"] == "nosniff"
    assert "content-security-policy" not in answer.headers

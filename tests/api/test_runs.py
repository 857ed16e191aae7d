"""Runs over HTTP: 202 and a worker, events to the end, trace, cancel, paging, 429, telemetry."""

from __future__ import annotations

import json
import socket
import threading
import time
from collections.abc import Callable, Iterator, Set
from contextlib import AbstractContextManager, contextmanager, nullcontext
from pathlib import Path

import httpx
import pytest

from api.run_program import Cell, ReplanProgram, scripted_cell
from api.storage.database import make_engine
from api.storage.run_store import RunStore
from domain.observation import Observation
from domain.outcome import Outcome, Telemetry
from sim.doubles.scripted_cell import ScriptedCell
from sim.scenario import Scenario

PNG = b"\x89PNG\r\n\x1a\n" + b"\x00" * 16


def scenario_text(fasteners: int, name: str = "inline-pack") -> str:
    rows = "".join(
        f"  - {{id: s{i + 1}, size: M8, cover: top, at: [{0.02 * i:.2f}, 0.0], engaged_length_mm: 8.0}}\n"
        for i in range(fasteners)
    )
    return (
        f"name: {name}\nseed: 5\ncovers:\n  - {{id: top, center: [0.0, 0.0, 0.1], size: [0.6, 0.2]}}\n"
        f"fasteners:\n{rows}"
    )


class SlowCell:
    """The scripted cell, slowed down per action, adding a camera frame and a force series."""

    def __init__(self, inner: ScriptedCell, delay: float, gate: threading.Event | None = None) -> None:
        self.inner = inner
        self.delay = delay
        self.gate = gate

    def action_names(self) -> Set[str]:
        return self.inner.action_names()

    def initial_observation(self) -> Observation:
        return self.inner.initial_observation()

    def execute(self, action: str, args: tuple[str, ...], observation: Observation) -> Outcome:
        if self.gate is not None:
            self.gate.wait(timeout=30)
        time.sleep(self.delay)
        outcome = self.inner.execute(action, args, observation)
        telemetry = Telemetry(series={"force_z": (0.0, 1.5, 3.0)}, images={"camera": PNG})
        return Outcome(
            outcome.status,
            outcome.reason,
            outcome.readings,
            outcome.tool,
            outcome.obstacles,
            telemetry,
            outcome.sim_seconds,
        )

    def time(self) -> float:
        return self.inner.time()


def slow_program(delay: float, gate: threading.Event | None = None) -> ReplanProgram:
    def factory(scenario: Scenario, seed: int, grounding: str) -> AbstractContextManager[Cell]:
        return nullcontext(
            Cell(SlowCell(ScriptedCell.random_pack(len(scenario.fasteners), seed=seed), delay, gate))
        )

    return ReplanProgram(factory)


def wait_for(
    client: httpx.Client, run_id: str, done: Callable[[dict[str, object]], bool]
) -> dict[str, object]:
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        run = client.get(f"/v1/runs/{run_id}").json()
        if done(run):
            return dict(run)
        time.sleep(0.05)
    raise AssertionError(f"run {run_id} did not get there: {run}")


def ended(run: dict[str, object]) -> bool:
    return run["status"] not in ("queued", "running")


@contextmanager
def events_of(
    client: httpx.Client, run_id: str, **headers: str
) -> Iterator[list[tuple[int, str, dict[str, object]]]]:
    events: list[tuple[int, str, dict[str, object]]] = []
    with client.stream("GET", f"/v1/runs/{run_id}/events", headers=headers) as stream:
        assert stream.headers["content-type"].startswith("text/event-stream")
        fields: dict[str, str] = {}
        for line in stream.iter_lines():
            if not line:
                if "event" in fields:
                    events.append((int(fields["id"]), fields["event"], json.loads(fields["data"])))
                fields = {}
            elif not line.startswith(":"):
                key, _, value = line.partition(": ")
                fields[key] = value
    yield events


def test_run_is_accepted_then_executed_in_a_worker(client: httpx.Client) -> None:
    response = client.post("/v1/runs", json={"scenario": "m10_single", "seed": 3})
    assert response.status_code == 202, response.text
    run = response.json()
    assert run["status"] in ("queued", "running") and response.headers["location"] == f"/v1/runs/{run['id']}"
    assert run["progress"]["fasteners_total"] == 1
    with events_of(client, run["id"]) as events:
        kinds = [kind for _, kind, _ in events]
    assert kinds[0] == "run-started" and kinds[-1] == "run-finished"
    assert {"step-started", "step-finished", "fastener-outcome"} <= set(kinds)
    assert [seq for seq, _, _ in events] == list(range(len(events)))
    final = client.get(f"/v1/runs/{run['id']}").json()
    assert final["status"] == "succeeded" and final["progress"]["fasteners_done"] == 1
    trace = client.get(f"/v1/runs/{run['id']}/trace").json()
    assert trace["status"] == "completed" and len(trace["steps"]) == final["progress"]["steps"]
    assert trace["scenario"] == "m10_single" and trace["seed"] == 3
    assert [s["index"] for s in trace["steps"]] == list(range(len(trace["steps"])))


def test_events_resume_after_last_event_id(client: httpx.Client) -> None:
    run_id = client.post("/v1/runs", json={"scenario": "m10_single"}).json()["id"]
    with events_of(client, run_id) as everything:
        pass
    with events_of(client, run_id, **{"Last-Event-ID": "2"}) as rest:
        pass
    assert rest == everything[3:]


def test_inline_scenario_and_scenario_errors(client: httpx.Client) -> None:
    accepted = client.post("/v1/runs", json={"scenario_text": scenario_text(2), "seed": 11})
    assert accepted.status_code == 202 and accepted.json()["scenario"] == "inline-pack"
    bad = client.post(
        "/v1/runs",
        json={"scenario_text": scenario_text(1).replace("engaged_length_mm: 8.0", "engaged_length_mm: -8.0")},
    )
    assert bad.status_code == 422 and bad.json()["type"].endswith("/invalid-scenario")
    assert bad.json()["line"] is not None
    unknown = client.post("/v1/runs", json={"scenario": "m10_singel"})
    assert unknown.status_code == 422 and "m10_single" in unknown.json()["detail"]
    both = client.post("/v1/runs", json={"scenario": "m10_single", "scenario_text": "x"})
    assert both.status_code == 422
    wait_for(client, accepted.json()["id"], ended)


def test_cancel_stops_a_running_run(make_client: Callable[..., httpx.Client]) -> None:
    client = make_client(program=slow_program(0.05))
    run_id = client.post("/v1/runs", json={"scenario_text": scenario_text(8)}).json()["id"]
    wait_for(client, run_id, lambda r: r["progress"]["steps"] >= 2)  # type: ignore[index]
    cancelled = client.post(f"/v1/runs/{run_id}/cancel")
    assert cancelled.status_code == 202 and cancelled.json()["cancel_requested"]
    final = wait_for(client, run_id, ended)
    assert final["status"] == "cancelled"
    trace = client.get(f"/v1/runs/{run_id}/trace").json()
    assert trace["status"] == "interrupted" and len(trace["steps"]) == final["progress"]["steps"]  # type: ignore[index]
    again = client.post(f"/v1/runs/{run_id}/cancel")
    assert again.status_code == 409 and again.json()["type"].endswith("/run-ended")


def test_full_workers_answer_429_and_queued_runs_cancel_at_once(
    make_client: Callable[..., httpx.Client],
) -> None:
    gate = threading.Event()
    client = make_client(program=slow_program(0.0, gate), max_concurrent_runs=1, max_queued_runs=1)
    body = {"scenario_text": scenario_text(1)}
    first = client.post("/v1/runs", json=body).json()["id"]
    second = client.post("/v1/runs", json=body).json()["id"]
    full = client.post("/v1/runs", json=body)
    assert full.status_code == 429 and full.headers["retry-after"] == "5"
    assert full.json()["type"].endswith("/too-many-runs")
    queued = client.post(f"/v1/runs/{second}/cancel").json()
    assert queued["status"] == "cancelled"
    gate.set()
    assert wait_for(client, first, ended)["status"] == "succeeded"
    third = client.post("/v1/runs", json=body)
    assert third.status_code == 202
    wait_for(client, third.json()["id"], ended)


def test_runs_are_paged_and_filtered(client: httpx.Client) -> None:
    ids = [
        client.post("/v1/runs", json={"scenario": "m10_single", "seed": s}).json()["id"] for s in (1, 2, 3)
    ]
    for run_id in ids:
        wait_for(client, run_id, ended)
    page = client.get("/v1/runs", params={"limit": 2}).json()
    assert page["total"] == 3 and [r["id"] for r in page["items"]] == ids[::-1][:2]
    rest = client.get("/v1/runs", params={"limit": 2, "offset": 2}).json()
    assert [r["id"] for r in rest["items"]] == [ids[0]]
    assert [r["id"] for r in client.get("/v1/runs", params={"seed": 2}).json()["items"]] == [ids[1]]
    assert client.get("/v1/runs", params={"status": "running"}).json()["total"] == 0
    assert client.get("/v1/runs", params={"scenario": "m10_single"}).json()["total"] == 3
    assert client.get("/v1/runs", params={"status": "bogus"}).status_code == 422


def test_telemetry_is_served_with_its_media_type(make_client: Callable[..., httpx.Client]) -> None:
    client = make_client(program=slow_program(0.0))
    run_id = client.post("/v1/runs", json={"scenario_text": scenario_text(1)}).json()["id"]
    wait_for(client, run_id, ended)
    index = client.get(f"/v1/runs/{run_id}/telemetry").json()
    assert {(t["name"], t["media_type"]) for t in index} == {
        ("camera", "image/png"),
        ("force_z", "application/json"),
    }
    frame = client.get(index[0]["href"] if index[0]["name"] == "camera" else index[1]["href"])
    assert frame.headers["content-type"] == "image/png" and frame.content == PNG
    series = next(t for t in index if t["name"] == "force_z")
    assert client.get(series["href"]).json() == [0.0, 1.5, 3.0]
    assert client.get(f"/v1/runs/{run_id}/telemetry/999/camera").status_code == 404


def test_unknown_runs_are_404(client: httpx.Client) -> None:
    for path in ("/v1/runs/nope", "/v1/runs/nope/trace", "/v1/runs/nope/events", "/v1/runs/nope/telemetry"):
        response = client.get(path)
        assert response.status_code == 404 and response.json()["type"].endswith("/not-found"), path
    assert client.post("/v1/runs/nope/cancel").status_code == 404


def test_viewer_page_embeds_the_trace(client: httpx.Client) -> None:
    run_id = client.post("/v1/runs", json={"scenario": "m10_single", "seed": 9}).json()["id"]
    wait_for(client, run_id, ended)
    page = client.get(f"/viewer/{run_id}")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    opening = '<script id="trace-data" type="application/json">'
    embedded = page.text.split(opening, 1)[1].split("</script>", 1)[0]
    data = json.loads(embedded)
    assert data["scenario"] == "m10_single" and data["seed"] == 9
    assert data["image_url"] == f"/v1/runs/{run_id}/telemetry/{{step}}/{{name}}"
    assert client.get("/viewer/nope").status_code == 404


@pytest.mark.parametrize("path", ["/v1/runs", "/v1/runs/x/cancel"])
def test_run_mutations_need_the_api_key(make_client: Callable[..., httpx.Client], path: str) -> None:
    client = make_client(api_key="k")
    assert client.post(path, json={"scenario": "m10_single"}).status_code == 401


@pytest.mark.slow
def test_a_library_scenario_runs_in_the_simulator(make_client: Callable[..., httpx.Client]) -> None:
    client = make_client(executor="sim")
    run_id = client.post("/v1/runs", json={"scenario": "m10_single", "seed": 1}).json()["id"]
    with events_of(client, run_id) as events:
        outcomes = [data for _, kind, data in events if kind == "fastener-outcome"]
    run = client.get(f"/v1/runs/{run_id}").json()
    assert run["status"] == "succeeded" and run["progress"]["fasteners_done"] == 1
    assert [o["fastener"] for o in outcomes] == ["s1"]
    assert outcomes[0]["outcome"] in ("removed", "handed-over")
    trace = client.get(f"/v1/runs/{run_id}/trace").json()
    assert trace["steps"][0]["action"] == "(locate s1)" and trace["sim_seconds"] > 0


def test_a_crashing_run_fails_without_leaking_its_fault(make_client: Callable[..., httpx.Client]) -> None:
    def crash(spec, observer, should_stop):  # type: ignore[no-untyped-def]
        raise RuntimeError("secret internals")

    client = make_client(program=crash)
    run_id = client.post("/v1/runs", json={"scenario": "m10_single"}).json()["id"]
    run = wait_for(client, run_id, ended)
    assert run["status"] == "failed" and "secret" not in str(run)
    trace = client.get(f"/v1/runs/{run_id}/trace").json()
    assert trace["status"] == "failed" and trace["steps"] == []


def test_runs_of_a_dead_process_are_reaped_while_the_service_lives(
    make_client: Callable[..., httpx.Client], tmp_path: Path
) -> None:
    client = make_client()
    database = next(tmp_path.glob("app*/unfasten.db"))
    engine = make_engine(f"sqlite:///{database}")
    store = RunStore(engine)
    dead_owner = f"{socket.gethostname()}:{2**22 + 7}:gone"  # above any pid this kernel hands out
    store.create("orphan", "m10_single", "", 1, dead_owner)
    store.start("orphan", dead_owner)
    run = wait_for(client, "orphan", ended)
    assert run["status"] == "interrupted" and dead_owner in str(run["reason"])
    engine.dispose()


@pytest.mark.slow
def test_runs_in_child_processes_finish_and_cancel(make_client: Callable[..., httpx.Client]) -> None:
    scripted = make_client(program=ReplanProgram(scripted_cell), run_isolation="process")
    done = scripted.post("/v1/runs", json={"scenario": "m10_single", "seed": 4}).json()["id"]
    with events_of(scripted, done) as events:
        kinds = [kind for _, kind, _ in events]
    assert kinds[0] == "run-started" and kinds[-1] == "run-finished" and "step-finished" in kinds
    assert scripted.get(f"/v1/runs/{done}").json()["status"] == "succeeded"
    simulated = make_client(executor="sim", run_isolation="process")
    long = simulated.post("/v1/runs", json={"scenario": "m10_single"}).json()["id"]
    wait_for(simulated, long, lambda r: r["progress"]["steps"] >= 1)  # type: ignore[index]
    simulated.post(f"/v1/runs/{long}/cancel")
    final = wait_for(simulated, long, ended)
    assert final["status"] == "cancelled"
    steps = simulated.get(f"/v1/runs/{long}/trace").json()["steps"]
    assert len(steps) == final["progress"]["steps"]  # type: ignore[index]

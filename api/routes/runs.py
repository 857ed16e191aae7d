"""Runs: create (202), list with filters, status, cancel, server-sent events."""

from __future__ import annotations

import asyncio
import json
import uuid
from collections.abc import AsyncIterator
from importlib import resources
from typing import Annotated

import yaml
from fastapi import APIRouter, Header, Query, Request, Response
from fastapi.exceptions import RequestValidationError
from fastapi.responses import StreamingResponse
from starlette.concurrency import run_in_threadpool

from api.deps import ApiKeyDep, ReadKeyDep, SettingsDep, StoreDep, WorkerDep
from api.run_program import RunSpec
from api.schemas.problems import PROBLEM_RESPONSES
from api.schemas.runs import RunCreate, RunPublic, RunsPublic
from api.storage.records import EventKind, RunQuery, RunRecord, RunStatus
from api.storage.run_store import RunStore
from domain.errors import NotFoundError, RunEndedError, ScenarioError, lookup
from sim.scenario import Scenario, library, parse_scenario

router = APIRouter(prefix="/v1/runs", tags=["runs"])
POLL_SECONDS = 0.2
KEEPALIVE_SECONDS = 15.0
MAX_SCENARIO_NAME = 200
MAX_EVENT_ID = 2**31 - 1  # event sequence numbers are 32-bit integers in the store


def load_run(store: RunStore, run_id: str) -> RunRecord:
    """Return a run or raise 404."""
    run = store.get(run_id)
    if run is None:
        raise NotFoundError(f"no run {run_id!r}")
    return run


def _scenario_text(body: RunCreate) -> tuple[str, str]:
    """Return the scenario's source name and text (library names only, never server paths)."""
    if body.scenario is not None:
        name = lookup({n: n for n in library()}, body.scenario, "scenario")
        return name, (resources.files("sim") / "scenarios" / f"{name}.yaml").read_text()
    assert body.scenario_text is not None
    return "inline", body.scenario_text


def _parse(text: str, source: str) -> Scenario:
    """Validate a scenario; YAML reader faults (e.g. control characters) are scenario errors too."""
    try:
        return parse_scenario(text, source=source)
    except yaml.YAMLError as error:
        raise ScenarioError(f"not YAML: {error}", source=source) from None


@router.post(
    "", status_code=202, response_model=RunPublic, dependencies=[ApiKeyDep], responses=PROBLEM_RESPONSES
)
def create_run(body: RunCreate, store: StoreDep, worker: WorkerDep, response: Response) -> RunPublic:
    """Accept a run of a scenario and seed; it executes in a worker. 429 when the workers are full."""
    source, text = _scenario_text(body)
    scenario = _parse(text, source if source != "inline" else "<inline scenario>")
    if len(scenario.name) > MAX_SCENARIO_NAME:  # the store keeps a name of at most this many
        raise ScenarioError(
            f"the name has {len(scenario.name)} characters; at most {MAX_SCENARIO_NAME}",
            source="<inline scenario>",
            field="name",
        )
    seed = scenario.seed if body.seed is None else body.seed
    run_id = uuid.uuid4().hex
    worker.reserve(run_id)  # CapacityError (429) when every slot is taken
    try:
        run = store.create(run_id, scenario.name, text, seed, worker.owner, len(scenario.fasteners))
    except Exception:
        worker.release(run_id)
        raise
    worker.submit(RunSpec(run_id, scenario.name, text, seed, body.max_steps))
    response.headers["Location"] = f"/v1/runs/{run_id}"
    return RunPublic.of(run)


@router.get("", response_model=RunsPublic, dependencies=[ReadKeyDep], responses=PROBLEM_RESPONSES)
def list_runs(
    store: StoreDep,
    settings: SettingsDep,
    status: RunStatus | None = None,
    scenario: Annotated[str | None, Query(max_length=200)] = None,
    seed: Annotated[int | None, Query(ge=0, le=2**63 - 1)] = None,
    limit: Annotated[int, Query(ge=1, le=1000)] = 20,
    offset: Annotated[int, Query(ge=0, le=10**9)] = 0,
) -> RunsPublic:
    """List runs, newest first, filtered by status, scenario name and seed."""
    page = store.page(RunQuery(status, scenario, seed, min(limit, settings.page_size_limit), offset))
    return RunsPublic(
        items=[RunPublic.of(r) for r in page.items], total=page.total, limit=page.limit, offset=offset
    )


@router.get("/{run_id}", response_model=RunPublic, dependencies=[ReadKeyDep], responses=PROBLEM_RESPONSES)
def get_run(run_id: str, store: StoreDep) -> RunPublic:
    """Return a run's status and progress."""
    return RunPublic.of(load_run(store, run_id))


@router.post(
    "/{run_id}/cancel",
    status_code=202,
    response_model=RunPublic,
    dependencies=[ApiKeyDep],
    responses=PROBLEM_RESPONSES,
)
def cancel_run(run_id: str, store: StoreDep) -> RunPublic:
    """Ask a run to stop: a queued one is cancelled now, a running one at its next step. 409 if ended."""
    run = load_run(store, run_id)
    if not run.status.active:
        raise RunEndedError(f"run {run_id} already ended: {run.status.value}")
    after = store.request_cancel(run_id)
    return RunPublic.of(after or run)


@router.get(
    "/{run_id}/events",
    dependencies=[ReadKeyDep],
    responses={
        200: {"content": {"text/event-stream": {}}, "description": "server-sent events"},
        **PROBLEM_RESPONSES,
    },
)
async def run_events(
    run_id: str,
    store: StoreDep,
    request: Request,
    last_event_id: Annotated[
        str | None,
        Header(pattern=r"^[0-9]{1,10}$", description="the id of the last event seen (an integer)"),
    ] = None,
) -> StreamingResponse:
    """Stream the run's events (step started / finished, replan, fastener outcome, run finished)."""
    after = -1 if last_event_id is None else int(last_event_id)
    if after > MAX_EVENT_ID:
        limit = f"at most {MAX_EVENT_ID}"
        where = ("header", "last-event-id")
        raise RequestValidationError([{"loc": where, "msg": limit, "type": "less_than_equal"}])
    await run_in_threadpool(load_run, store, run_id)
    return StreamingResponse(
        _event_stream(store, run_id, after, request),
        media_type="text/event-stream",
        headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"},
    )


async def _event_stream(store: RunStore, run_id: str, after: int, request: Request) -> AsyncIterator[str]:
    idle = 0.0
    while True:
        events = await run_in_threadpool(store.events_after, run_id, after)
        for event in events:
            after = event.seq
            yield f"id: {event.seq}\nevent: {event.kind}\ndata: {json.dumps(dict(event.data))}\n\n"
            if event.kind == EventKind.RUN_FINISHED:
                return
        if events:
            idle = 0.0
            continue
        if await request.is_disconnected():
            return
        run = await run_in_threadpool(store.get, run_id)
        if (
            run is None
            or not run.status.active
            and not await run_in_threadpool(store.events_after, run_id, after)
        ):
            return
        await asyncio.sleep(POLL_SECONDS)
        idle += POLL_SECONDS
        if idle >= KEEPALIVE_SECONDS:
            idle = 0.0
            yield ": keep-alive\n\n"

"""A run's trace (its steps so far, even after a restart) and its telemetry (PNG frames, JSON series)."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, Response

from api.deps import ReadKeyDep, StoreDep
from api.routes.runs import load_run
from api.schemas.problems import PROBLEM_RESPONSES
from api.schemas.runs import TelemetryEntryPublic
from api.storage.records import RunRecord, RunStatus, StepRecord
from domain.errors import NotFoundError
from planner.trace import RunStatus as TraceStatus
from planner.trace import Trace

router = APIRouter(prefix="/v1/runs/{run_id}", tags=["traces"], dependencies=[ReadKeyDep])

_TRACE_STATUS = {
    RunStatus.QUEUED: TraceStatus.RUNNING,
    RunStatus.RUNNING: TraceStatus.RUNNING,
    RunStatus.CANCELLED: TraceStatus.INTERRUPTED,
    RunStatus.INTERRUPTED: TraceStatus.INTERRUPTED,
}


def assemble_trace(run: RunRecord, steps: list[StepRecord]) -> Trace:
    """Return the trace of a run from its summary (if it ended) and its committed steps."""
    data: dict[str, object] = (
        dict(run.summary) if run.summary else {"scenario": run.scenario, "seed": run.seed}
    )
    if run.status in _TRACE_STATUS:
        data["status"] = _TRACE_STATUS[run.status].value
    if run.status is RunStatus.INTERRUPTED or (run.status is RunStatus.FAILED and not run.summary):
        data["message"] = run.reason
    if run.status is RunStatus.FAILED and not run.summary:
        data["status"] = TraceStatus.FAILED.value
    data["steps"] = [s.data for s in steps]
    return Trace.model_validate(data)


@router.get("/trace", response_model=Trace, responses=PROBLEM_RESPONSES)
def get_trace(run_id: str, store: StoreDep) -> Trace:
    """Return the run's trace: every committed step, and the summary once the run ended."""
    run = load_run(store, run_id)
    return assemble_trace(run, store.steps(run_id))


@router.get("/telemetry", response_model=list[TelemetryEntryPublic], responses=PROBLEM_RESPONSES)
def list_telemetry(run_id: str, store: StoreDep) -> list[TelemetryEntryPublic]:
    """List the run's telemetry: camera frames (PNG) and force series (JSON), by step."""
    load_run(store, run_id)
    return [
        TelemetryEntryPublic(
            step=t.step,
            name=t.name,
            media_type=t.media_type,
            href=f"/v1/runs/{run_id}/telemetry/{t.step}/{t.name}",
        )
        for t in store.telemetry_index(run_id)
    ]


@router.get(
    "/telemetry/{step}/{name}",
    responses={
        200: {"content": {"image/png": {}, "application/json": {}}, "description": "the telemetry item"},
        **PROBLEM_RESPONSES,
    },
)
def get_telemetry(
    run_id: str,
    step: Annotated[int, Path(ge=0, le=10**9)],
    name: Annotated[str, Path(max_length=100)],
    store: StoreDep,
) -> Response:
    """Return one telemetry item with its media type."""
    item = store.telemetry(run_id, step, name)
    if item is None:
        raise NotFoundError(f"run {run_id!r} has no telemetry {name!r} at step {step}")
    return Response(item.content, media_type=item.media_type)

"""One run from start to stored outcome, in a worker thread or in a child process of its own.

A child process (the default isolation) keeps the simulator's CPU and memory out of the request
handlers' interpreter. It opens its own store and stops at its next step on SIGTERM or a cancel
request; a watchdog thread ends it at once when the service process is gone (SIGKILL), so that
no step is committed after the service died. (Its parent is the forkserver, which outlives the
service while children live, hence the service pid rather than the parent's.) A service that
was killed but not yet reaped (a zombie) counts as gone (``api/process_liveness.py``), and a
step is committed only while the service lives.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import threading
import time
from collections.abc import Callable, Mapping

from api.process_liveness import alive
from api.run_program import RunProgram, RunSpec
from api.storage.database import make_engine
from api.storage.records import EventKind, RunStatus, StepCommit, StepRecord, TelemetryItem
from api.storage.run_store import RunStore
from domain.errors import RunEndedError, UnfastenError
from domain.outcome import Telemetry
from planner.trace import RunStatus as TraceStatus
from planner.trace import Trace, TraceStep

log = logging.getLogger("unfasten.api.runs")
WATCH_SECONDS = 0.1
INTERNAL_FAULT = "the run failed inside the service; the fault is logged"


class StepRecorder:
    """The loop's observer: commits each step and forwards events to the store."""

    def __init__(self, store: RunStore, run_id: str, service_pid: int | None = None) -> None:
        self.store = store
        self.run_id = run_id
        self.service_pid = service_pid  # in a run's own process: commit only while the service lives

    def on_step(self, trace: Trace, step: TraceStep, telemetry: Telemetry) -> None:
        """Commit the step, its telemetry and a step-finished event in one transaction."""
        items = [TelemetryItem(step.index, name, "image/png", png) for name, png in telemetry.images.items()]
        items += [
            TelemetryItem(step.index, name, "application/json", json.dumps(list(values)).encode())
            for name, values in telemetry.series.items()
        ]
        finished = {
            "index": step.index,
            "action": step.action,
            "fastener": step.fastener,
            "outcome": step.outcome,
            "reason": step.outcome_reason,
            "replan_cause": step.replan_cause,
        }
        record = StepRecord(
            step.index, step.action or "", step.outcome or "done", step.model_dump(mode="json")
        )
        commit = StepCommit(record, tuple(items), ((EventKind.STEP_FINISHED, finished),))
        if self.service_pid is not None and not alive(self.service_pid):
            raise RunEndedError(f"run {self.run_id}: the service process ended")
        self.store.commit_step(self.run_id, commit)

    def on_event(self, kind: str, payload: Mapping[str, object]) -> None:
        """Store replan, fastener-outcome and step-started events (run-finished comes with the status)."""
        if kind != EventKind.RUN_FINISHED:
            self.store.append_event(self.run_id, kind, dict(payload))


def execute_run(
    store: RunStore,
    program: RunProgram,
    spec: RunSpec,
    stopping: Callable[[], bool],
    service_pid: int | None = None,
) -> None:
    """Run a started run to its end and store how it ended; ``stopping`` means the service stops.

    Given ``service_pid`` (a run in its own process), no step is committed once that process ended.
    """
    recorder = StepRecorder(store, spec.run_id, service_pid)

    def should_stop() -> bool:
        return stopping() or store.cancel_requested(spec.run_id)

    try:
        trace = program(spec, recorder, should_stop)
    except RunEndedError:
        return  # reaped or cancelled meanwhile: it keeps the steps it had
    except UnfastenError as error:
        store.finish(spec.run_id, RunStatus.FAILED, str(error))
        return
    except Exception:  # noqa: BLE001 - a run must never take its worker down
        log.exception("run %s failed", spec.run_id)
        store.finish(spec.run_id, RunStatus.FAILED, INTERNAL_FAULT)
        return
    status = status_of(trace, stopping(), store.cancel_requested(spec.run_id))
    store.finish(spec.run_id, status, trace.message, trace.model_dump(mode="json", exclude={"steps"}))


def status_of(trace: Trace, service_stopping: bool, cancel_requested: bool) -> RunStatus:
    """Return the stored status of a finished loop."""
    if trace.status is TraceStatus.COMPLETED:
        return RunStatus.SUCCEEDED
    if trace.status is TraceStatus.INTERRUPTED:
        return RunStatus.CANCELLED if cancel_requested and not service_stopping else RunStatus.INTERRUPTED
    return RunStatus.FAILED


def run_in_child(spec: RunSpec, program: RunProgram, database_url: str, service_pid: int) -> None:
    """Entry point of a run's own process."""
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    threading.Thread(target=_watch, args=(service_pid,), name="unfasten-watchdog", daemon=True).start()
    engine = make_engine(database_url)
    try:
        execute_run(RunStore(engine), program, spec, stop.is_set, service_pid)
    finally:
        engine.dispose()


def _watch(service_pid: int) -> None:
    """Exit this process as soon as the service process has ended (gone, or a zombie)."""
    while True:
        time.sleep(WATCH_SECONDS)
        if not alive(service_pid):
            os._exit(3)  # no cleanup: every committed step is already durable

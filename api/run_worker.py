"""Runs execute here, in a pool of worker threads, never in a request handler.

Each finished step is committed in its own transaction as it happens (with its telemetry and
events), so a process killed mid-run leaves every step so far; at the next start
:func:`recover_orphans` marks such runs interrupted. A heartbeat thread proves liveness to
other processes sharing the store, and reaps the runs of processes that died while this one lives.
"""

from __future__ import annotations

import json
import logging
import os
import socket
import threading
import uuid
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from datetime import timedelta

from api.run_program import RunProgram, RunSpec
from api.storage.records import EventKind, RunRecord, RunStatus, StepCommit, StepRecord, TelemetryItem, now
from api.storage.run_store import RunStore
from domain.errors import UnfastenError
from planner.trace import RunStatus as TraceStatus
from planner.trace import Trace, TraceStep
from primitives.outcome import Telemetry

log = logging.getLogger("unfasten.api.runs")


class WorkerFullError(Exception):
    """Every worker is busy and the queue is full."""


def make_owner() -> str:
    """Return this process's owner id: host, pid and a token (pids are reused)."""
    return f"{socket.gethostname()}:{os.getpid()}:{uuid.uuid4().hex[:8]}"


def is_orphaned(run: RunRecord, me: str, stale_after: timedelta) -> bool:
    """Return whether ``run``'s process is gone: a dead pid on this host, or a stale heartbeat."""
    if run.owner == me:
        return False
    host, _, rest = run.owner.partition(":")
    pid_text = rest.partition(":")[0]
    if host == socket.gethostname() and pid_text.isdigit():
        return int(pid_text) == os.getpid() or not _alive(int(pid_text))
    beat = run.heartbeat_at or run.created_at
    return now() - beat > stale_after


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def recover_orphans(store: RunStore, me: str, heartbeat_seconds: float) -> list[str]:
    """Mark runs whose process died as interrupted; return their ids."""
    stale = timedelta(seconds=3 * heartbeat_seconds)
    return store.recover(lambda run: is_orphaned(run, me, stale))


class StepRecorder:
    """The loop's observer: commits each step and forwards events to the store."""

    def __init__(self, store: RunStore, run_id: str) -> None:
        self.store = store
        self.run_id = run_id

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
        self.store.commit_step(
            self.run_id, StepCommit(record, tuple(items), ((EventKind.STEP_FINISHED, finished),))
        )

    def on_event(self, kind: str, payload: Mapping[str, object]) -> None:
        """Store replan, fastener-outcome and step-started events (run-finished comes with the status)."""
        if kind != EventKind.RUN_FINISHED:
            self.store.append_event(self.run_id, kind, dict(payload))


class RunWorker:
    """A bounded pool of run threads with a heartbeat, owned by one service process."""

    def __init__(
        self,
        store: RunStore,
        program: RunProgram,
        workers: int,
        capacity: int,
        heartbeat_seconds: float,
        owner: str | None = None,
    ) -> None:
        self.store = store
        self.program = program
        self.capacity = capacity
        self.owner = owner or make_owner()
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="unfasten-run")
        self._active: set[str] = set()
        self._lock = threading.Lock()
        self._stopping = threading.Event()
        self._heartbeat = threading.Thread(
            target=self._beat, args=(heartbeat_seconds,), name="unfasten-heartbeat", daemon=True
        )
        self._heartbeat.start()

    def reserve(self, run_id: str) -> None:
        """Take a slot for a new run; raise WorkerFullError when none is left."""
        with self._lock:
            if len(self._active) >= self.capacity:
                raise WorkerFullError(
                    f"{len(self._active)} runs are queued or running (capacity {self.capacity})"
                )
            self._active.add(run_id)

    def release(self, run_id: str) -> None:
        """Give back a slot taken by :meth:`reserve`."""
        with self._lock:
            self._active.discard(run_id)

    def submit(self, spec: RunSpec) -> None:
        """Queue a reserved run for execution."""
        self._pool.submit(self._execute, spec)

    @property
    def active(self) -> int:
        """Return how many runs this worker has queued or running."""
        with self._lock:
            return len(self._active)

    def shutdown(self, wait: bool = True) -> None:
        """Stop: running loops end at their next step and are marked interrupted."""
        self._stopping.set()
        self._pool.shutdown(wait=wait, cancel_futures=True)
        with self._lock:
            left = list(self._active)
        for run_id in left:
            self.store.finish(run_id, RunStatus.INTERRUPTED, "the service shut down before the run ended")

    def _execute(self, spec: RunSpec) -> None:
        try:
            if self._stopping.is_set() or not self.store.start(spec.run_id, self.owner):
                return
            self._run(spec)
        except Exception:  # noqa: BLE001 - a run must never take the worker thread down
            log.exception("run %s failed", spec.run_id)
            self.store.finish(
                spec.run_id, RunStatus.FAILED, "the run failed inside the service; the fault is logged"
            )
        finally:
            self.release(spec.run_id)

    def _run(self, spec: RunSpec) -> None:
        recorder = StepRecorder(self.store, spec.run_id)

        def should_stop() -> bool:
            return self._stopping.is_set() or self.store.cancel_requested(spec.run_id)

        try:
            trace = self.program(spec, recorder, should_stop)
        except UnfastenError as error:
            self.store.finish(spec.run_id, RunStatus.FAILED, str(error))
            return
        status = self._status_of(trace, spec.run_id)
        summary = trace.model_dump(mode="json", exclude={"steps"})
        self.store.finish(spec.run_id, status, trace.message, summary)

    def _status_of(self, trace: Trace, run_id: str) -> RunStatus:
        if trace.status is TraceStatus.COMPLETED:
            return RunStatus.SUCCEEDED
        if trace.status is TraceStatus.INTERRUPTED:
            if self._stopping.is_set():
                return RunStatus.INTERRUPTED
            return RunStatus.CANCELLED if self.store.cancel_requested(run_id) else RunStatus.INTERRUPTED
        return RunStatus.FAILED

    def _beat(self, seconds: float) -> None:
        """Prove liveness, and reap runs of processes that died since (other workers, other hosts)."""
        while not self._stopping.wait(seconds):
            try:
                self.store.heartbeat(self.owner)
                reaped = recover_orphans(self.store, self.owner, seconds)
                if reaped:
                    log.warning(
                        "marked %d runs of dead processes interrupted: %s", len(reaped), ", ".join(reaped)
                    )
            except Exception:  # noqa: BLE001 - a lost heartbeat is retried at the next beat
                log.warning("heartbeat failed", exc_info=True)

"""Runs execute here, never in a request handler: a bounded pool of worker threads.

Each thread runs its run in place or (the default) in a child process of its own
(:mod:`api.run_execution`).

Each finished step is committed in its own transaction as it happens (with its telemetry and
events), so a process killed mid-run leaves every step so far; at the next start
:func:`recover_orphans` marks such runs interrupted. A heartbeat thread proves liveness to
other processes sharing the store, and reaps the runs of processes that died while this one lives.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import socket
import threading
import uuid
from concurrent.futures import ThreadPoolExecutor
from datetime import timedelta

from api.process_liveness import alive
from api.run_execution import INTERNAL_FAULT, execute_run, run_in_child
from api.run_program import RunProgram, RunSpec
from api.storage.records import RunRecord, RunStatus, now
from api.storage.run_store import RunStore
from domain.errors import CapacityError

log = logging.getLogger("unfasten.api.runs")
# Children fork from a single-threaded server that has imported the planner and the simulator once.
_CONTEXT = multiprocessing.get_context("forkserver")
_CONTEXT.set_forkserver_preload(["api.run_program"])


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
        return int(pid_text) == os.getpid() or not alive(int(pid_text))
    beat = run.heartbeat_at or run.created_at
    return now() - beat > stale_after


def recover_orphans(store: RunStore, me: str, heartbeat_seconds: float) -> list[str]:
    """Mark runs whose process died as interrupted; return their ids."""
    stale = timedelta(seconds=3 * heartbeat_seconds)
    return store.recover(lambda run: is_orphaned(run, me, stale))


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
        database_url: str | None = None,
    ) -> None:
        """Run in threads, or, given ``database_url``, each run in a child process of its own."""
        self.store = store
        self.program = program
        self.capacity = capacity
        self.owner = owner or make_owner()
        self.database_url = database_url
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="unfasten-run")
        self._active: set[str] = set()
        self._lock = threading.Lock()
        self._stopping = threading.Event()
        self._heartbeat = threading.Thread(
            target=self._beat, args=(heartbeat_seconds,), name="unfasten-heartbeat", daemon=True
        )
        self._heartbeat.start()

    def reserve(self, run_id: str) -> None:
        """Take a slot for a new run; raise CapacityError when none is left."""
        with self._lock:
            if len(self._active) >= self.capacity:
                raise CapacityError(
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
            if self.database_url is None:
                execute_run(self.store, self.program, spec, self._stopping.is_set)
            else:
                self._execute_in_child(spec, self.database_url)
        except Exception:  # noqa: BLE001 - a run must never take the worker thread down
            log.exception("run %s failed", spec.run_id)
            self.store.finish(spec.run_id, RunStatus.FAILED, INTERNAL_FAULT)
        finally:
            self.release(spec.run_id)

    def _execute_in_child(self, spec: RunSpec, database_url: str) -> None:
        """Run in a forked-server child; SIGTERM it when the service stops; a crash fails the run."""
        child = _CONTEXT.Process(
            target=run_in_child,
            args=(spec, self.program, database_url, os.getpid()),
            name=f"unfasten-run-{spec.run_id[:8]}",
        )
        child.start()
        terminated = False
        while child.exitcode is None:
            child.join(timeout=0.25)
            if self._stopping.is_set() and not terminated and child.exitcode is None:
                child.terminate()
                terminated = True
        if child.exitcode != 0:
            status = RunStatus.INTERRUPTED if self._stopping.is_set() else RunStatus.FAILED
            self.store.finish(spec.run_id, status, f"the run's process ended with exit code {child.exitcode}")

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

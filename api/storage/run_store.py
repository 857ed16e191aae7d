"""The run store: every write is one short transaction, so a killed process loses nothing committed."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from sqlalchemy import Engine, func, select, update
from sqlalchemy.orm import Session, sessionmaker

from api.storage.records import (
    EventKind,
    EventRecord,
    RunPage,
    RunQuery,
    RunRecord,
    RunStatus,
    StepCommit,
    StepRecord,
    TelemetryItem,
    now,
    utc,
)
from api.storage.tables import EventRow, RunRow, StepRow, TelemetryRow
from domain.errors import RunEndedError


class RunStore:
    """Runs, steps, events and telemetry over one SQLAlchemy engine (SQLite or PostgreSQL)."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        self._session = sessionmaker(engine, expire_on_commit=False)

    def create(
        self, run_id: str, scenario: str, scenario_text: str, seed: int, owner: str, fasteners: int = 0
    ) -> RunRecord:
        """Store a new queued run."""
        row = RunRow(
            id=run_id,
            status=RunStatus.QUEUED.value,
            scenario=scenario,
            scenario_text=scenario_text,
            seed=seed,
            created_at=now(),
            heartbeat_at=now(),
            owner=owner,
            cancel_requested=False,
            steps_done=0,
            fasteners_total=fasteners,
            fasteners_done=0,
            event_count=0,
            reason="",
        )
        with self._session.begin() as session:
            session.add(row)
        return _record(row)

    def start(self, run_id: str, owner: str) -> bool:
        """Mark a queued run running under ``owner``; return False if it is no longer queued."""
        moment = now()
        with self._session.begin() as session:
            changed = session.execute(
                update(RunRow)
                .where(RunRow.id == run_id, RunRow.status == RunStatus.QUEUED.value)
                .values(status=RunStatus.RUNNING.value, owner=owner, started_at=moment, heartbeat_at=moment)
            ).rowcount  # type: ignore[attr-defined]
            if changed:
                self._append(session, run_id, EventKind.RUN_STARTED, {"owner": owner})
        return bool(changed)

    def commit_step(self, run_id: str, commit: StepCommit) -> None:
        """Store a finished step with its telemetry and events, in one transaction.

        Raise RunEndedError if the run is no longer running (reaped as interrupted, say): a run
        that ended keeps exactly the steps it had.
        """
        step = commit.step
        with self._session.begin() as session:
            running = session.execute(
                update(RunRow)
                .where(RunRow.id == run_id, RunRow.status == RunStatus.RUNNING.value)
                .values(steps_done=RunRow.steps_done + 1, heartbeat_at=now())
            ).rowcount  # type: ignore[attr-defined]
            if not running:
                raise RunEndedError(f"run {run_id} is no longer running")
            session.add(
                StepRow(
                    run_id=run_id,
                    index=step.index,
                    action=step.action[:200],
                    status=step.status[:32],
                    data=dict(step.data),
                    created_at=now(),
                )
            )
            for item in commit.telemetry:
                session.add(
                    TelemetryRow(
                        run_id=run_id,
                        step=item.step,
                        name=item.name,
                        media_type=item.media_type,
                        content=item.content,
                    )
                )
            for kind, data in commit.events:
                self._append(session, run_id, kind, data)

    def append_event(self, run_id: str, kind: str, data: Mapping[str, Any]) -> int:
        """Store one event; return its sequence number."""
        with self._session.begin() as session:
            return self._append(session, run_id, kind, data)

    def finish(
        self, run_id: str, status: RunStatus, reason: str = "", summary: Mapping[str, Any] | None = None
    ) -> bool:
        """Mark an active run finished and emit run-finished; return False if it had already ended."""
        with self._session.begin() as session:
            return self._finish(session, run_id, status, reason, summary)

    def heartbeat(self, owner: str) -> None:
        """Prove that ``owner``'s queued and running runs are alive."""
        active = (RunStatus.QUEUED.value, RunStatus.RUNNING.value)
        with self._session.begin() as session:
            session.execute(
                update(RunRow)
                .where(RunRow.owner == owner, RunRow.status.in_(active))
                .values(heartbeat_at=now())
            )

    def request_cancel(self, run_id: str) -> RunRecord | None:
        """Cancel a queued run now, or flag a running one for its worker; return the run after."""
        with self._session.begin() as session:
            row = session.get(RunRow, run_id, with_for_update=True)
            if row is None:
                return None
            if row.status == RunStatus.QUEUED.value:
                self._finish(session, run_id, RunStatus.CANCELLED, "cancelled before it started", None)
            elif row.status == RunStatus.RUNNING.value:
                row.cancel_requested = True
        return self.get(run_id)

    def cancel_requested(self, run_id: str) -> bool:
        """Return whether a client asked the run to stop."""
        with self._session() as session:
            return bool(session.scalar(select(RunRow.cancel_requested).where(RunRow.id == run_id)))

    def get(self, run_id: str) -> RunRecord | None:
        """Return a run, or None."""
        with self._session() as session:
            row = session.get(RunRow, run_id)
            return None if row is None else _record(row)

    def scenario_text(self, run_id: str) -> str | None:
        """Return the scenario a run was started with."""
        with self._session() as session:
            return session.scalar(select(RunRow.scenario_text).where(RunRow.id == run_id))

    def page(self, query: RunQuery) -> RunPage:
        """Return a page of runs matching ``query``, newest first."""
        conditions = []
        if query.status is not None:
            conditions.append(RunRow.status == query.status.value)
        if query.scenario is not None:
            conditions.append(RunRow.scenario == query.scenario)
        if query.seed is not None:
            conditions.append(RunRow.seed == query.seed)
        with self._session() as session:
            total = session.scalar(select(func.count()).select_from(RunRow).where(*conditions)) or 0
            rows = session.scalars(
                select(RunRow)
                .where(*conditions)
                .order_by(RunRow.created_at.desc(), RunRow.id.desc())
                .limit(query.limit)
                .offset(query.offset)
            ).all()
            return RunPage(tuple(_record(r) for r in rows), int(total), query.limit, query.offset)

    def steps(self, run_id: str) -> list[StepRecord]:
        """Return every committed step of a run, in order."""
        with self._session() as session:
            rows = session.scalars(
                select(StepRow).where(StepRow.run_id == run_id).order_by(StepRow.index)
            ).all()
            return [StepRecord(r.index, r.action, r.status, r.data, utc(r.created_at)) for r in rows]

    def events_after(self, run_id: str, seq: int, limit: int = 500) -> list[EventRecord]:
        """Return events with a sequence number above ``seq``, in order."""
        with self._session() as session:
            rows = session.scalars(
                select(EventRow)
                .where(EventRow.run_id == run_id, EventRow.seq > seq)
                .order_by(EventRow.seq)
                .limit(limit)
            ).all()
            return [EventRecord(r.seq, r.kind, r.data, utc(r.created_at) or now()) for r in rows]

    def telemetry(self, run_id: str, step: int, name: str) -> TelemetryItem | None:
        """Return one telemetry blob, or None."""
        with self._session() as session:
            row = session.get(TelemetryRow, (run_id, step, name))
            return None if row is None else TelemetryItem(row.step, row.name, row.media_type, row.content)

    def telemetry_index(self, run_id: str) -> list[TelemetryItem]:
        """Return what telemetry a run has (without the blobs)."""
        with self._session() as session:
            rows = session.execute(
                select(TelemetryRow.step, TelemetryRow.name, TelemetryRow.media_type)
                .where(TelemetryRow.run_id == run_id)
                .order_by(TelemetryRow.step, TelemetryRow.name)
            ).all()
            return [TelemetryItem(step, name, media_type) for step, name, media_type in rows]

    def count_active(self, owner: str) -> int:
        """Return how many runs ``owner`` has queued or running."""
        active = (RunStatus.QUEUED.value, RunStatus.RUNNING.value)
        with self._session() as session:
            return int(
                session.scalar(
                    select(func.count())
                    .select_from(RunRow)
                    .where(RunRow.owner == owner, RunRow.status.in_(active))
                )
                or 0
            )

    def active(self) -> list[RunRecord]:
        """Return every queued or running run."""
        active = (RunStatus.QUEUED.value, RunStatus.RUNNING.value)
        with self._session() as session:
            return [
                _record(r) for r in session.scalars(select(RunRow).where(RunRow.status.in_(active))).all()
            ]

    def recover(self, is_orphaned: Callable[[RunRecord], bool]) -> list[str]:
        """Mark active runs whose process is gone as interrupted, keeping their steps; return their ids."""
        recovered = []
        for run in self.active():
            if not is_orphaned(run):
                continue
            reason = f"the process that ran it ({run.owner}) stopped after {run.steps_done} steps"
            if self.finish(run.id, RunStatus.INTERRUPTED, reason):
                recovered.append(run.id)
        return recovered

    def _finish(
        self,
        session: Session,
        run_id: str,
        status: RunStatus,
        reason: str,
        summary: Mapping[str, Any] | None,
    ) -> bool:
        active = (RunStatus.QUEUED.value, RunStatus.RUNNING.value)
        changed = session.execute(
            update(RunRow)
            .where(RunRow.id == run_id, RunRow.status.in_(active))
            .values(
                status=status.value,
                reason=reason,
                summary=dict(summary) if summary else None,
                finished_at=now(),
            )
        ).rowcount  # type: ignore[attr-defined]
        if changed:
            self._append(session, run_id, EventKind.RUN_FINISHED, {"status": status.value, "reason": reason})
        return bool(changed)

    @staticmethod
    def _append(session: Session, run_id: str, kind: str, data: Mapping[str, Any]) -> int:
        """Store an event under the next number; the counter update serialises writers of a run."""
        session.execute(update(RunRow).where(RunRow.id == run_id).values(event_count=RunRow.event_count + 1))
        seq = int(session.scalar(select(RunRow.event_count).where(RunRow.id == run_id)) or 1) - 1
        session.add(EventRow(run_id=run_id, seq=seq, kind=str(kind), data=dict(data), created_at=now()))
        if kind == EventKind.FASTENER_OUTCOME:
            session.execute(
                update(RunRow).where(RunRow.id == run_id).values(fasteners_done=RunRow.fasteners_done + 1)
            )
        return seq


def _record(row: RunRow) -> RunRecord:
    return RunRecord(
        id=row.id,
        status=RunStatus(row.status),
        scenario=row.scenario,
        seed=row.seed,
        created_at=utc(row.created_at) or now(),
        owner=row.owner,
        started_at=utc(row.started_at),
        finished_at=utc(row.finished_at),
        heartbeat_at=utc(row.heartbeat_at),
        cancel_requested=bool(row.cancel_requested),
        steps_done=row.steps_done,
        fasteners_total=row.fasteners_total,
        fasteners_done=row.fasteners_done,
        reason=row.reason,
        summary=row.summary,
    )

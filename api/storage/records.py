"""What the store hands out: frozen records, never live ORM objects."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from enum import StrEnum
from typing import Any


class RunStatus(StrEnum):
    """Where a run is in its life."""

    QUEUED = "queued"  # accepted, waiting for a worker
    RUNNING = "running"  # a worker is executing it; steps are committed as they happen
    SUCCEEDED = "succeeded"  # the loop ended with every fastener done (removed or handed over)
    FAILED = "failed"  # the loop ended without finishing the pack, or raised
    CANCELLED = "cancelled"  # a client asked it to stop
    INTERRUPTED = "interrupted"  # its process died; its steps so far are kept

    @property
    def active(self) -> bool:
        """Return whether the run may still change."""
        return self in (RunStatus.QUEUED, RunStatus.RUNNING)


class EventKind(StrEnum):
    """The kinds of progress events a run emits (the SSE ``event:`` field)."""

    RUN_STARTED = "run-started"
    STEP_STARTED = "step-started"
    STEP_FINISHED = "step-finished"
    REPLAN = "replan"
    FASTENER_OUTCOME = "fastener-outcome"
    RUN_FINISHED = "run-finished"


def utc(moment: datetime | None) -> datetime | None:
    """Return ``moment`` as an aware UTC datetime (SQLite hands back naive ones)."""
    if moment is None:
        return None
    return moment if moment.tzinfo is not None else moment.replace(tzinfo=UTC)


def now() -> datetime:
    """Return the current UTC time."""
    return datetime.now(UTC)


@dataclass(frozen=True)
class RunRecord:
    """A run as stored."""

    id: str
    status: RunStatus
    scenario: str
    seed: int
    created_at: datetime
    owner: str
    started_at: datetime | None = None
    finished_at: datetime | None = None
    heartbeat_at: datetime | None = None
    cancel_requested: bool = False
    steps_done: int = 0
    fasteners_total: int = 0
    fasteners_done: int = 0
    reason: str = ""
    summary: Mapping[str, Any] | None = None


@dataclass(frozen=True)
class StepRecord:
    """One committed step: the trace step's JSON plus its index, action and status for filtering."""

    index: int
    action: str
    status: str
    data: Mapping[str, Any]
    created_at: datetime | None = None


@dataclass(frozen=True)
class EventRecord:
    """One progress event."""

    seq: int
    kind: str
    data: Mapping[str, Any]
    created_at: datetime


@dataclass(frozen=True)
class TelemetryItem:
    """One telemetry blob of a step."""

    step: int
    name: str
    media_type: str
    content: bytes = b""


@dataclass(frozen=True)
class RunQuery:
    """Filters and a page of the run list."""

    status: RunStatus | None = None
    scenario: str | None = None
    seed: int | None = None
    limit: int = 20
    offset: int = 0


@dataclass(frozen=True)
class RunPage:
    """A page of runs, newest first, and how many match in all."""

    items: tuple[RunRecord, ...]
    total: int
    limit: int
    offset: int


@dataclass(frozen=True)
class StepCommit:
    """What a worker commits in one transaction when a step finishes."""

    step: StepRecord
    telemetry: tuple[TelemetryItem, ...] = ()
    events: tuple[tuple[str, Mapping[str, Any]], ...] = field(default_factory=tuple)

"""The store's tables; alembic migrations in ``api/migrations`` create exactly these.

The service keeps runs, steps, events and telemetry; a campaign (docs/campaigns.md) keeps one row
per task and one per fastener of a task, its world truth beside the reported outcome.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import (
    JSON,
    BigInteger,
    Boolean,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    LargeBinary,
    String,
    Text,
    UniqueConstraint,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column


class Base(DeclarativeBase):
    """Declarative base of the store."""


class RunRow(Base):
    """One scenario run: its request, status, progress and result summary."""

    __tablename__ = "runs"

    id: Mapped[str] = mapped_column(String(32), primary_key=True)
    status: Mapped[str] = mapped_column(String(16), index=True)
    scenario: Mapped[str] = mapped_column(String(200), index=True)
    scenario_text: Mapped[str] = mapped_column(Text)
    seed: Mapped[int] = mapped_column(BigInteger)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), index=True)
    started_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True))
    finished_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True))
    heartbeat_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True))
    owner: Mapped[str] = mapped_column(String(200))
    cancel_requested: Mapped[bool] = mapped_column(Boolean, default=False)
    steps_done: Mapped[int] = mapped_column(Integer, default=0)
    fasteners_total: Mapped[int] = mapped_column(Integer, default=0)
    fasteners_done: Mapped[int] = mapped_column(Integer, default=0)
    event_count: Mapped[int] = mapped_column(Integer, default=0)
    reason: Mapped[str] = mapped_column(Text, default="")
    summary: Mapped[dict[str, Any] | None] = mapped_column(JSON)


class StepRow(Base):
    """One committed step of a run's trace, as the trace model's JSON."""

    __tablename__ = "steps"

    run_id: Mapped[str] = mapped_column(ForeignKey("runs.id", ondelete="CASCADE"), primary_key=True)
    index: Mapped[int] = mapped_column(Integer, primary_key=True)
    action: Mapped[str] = mapped_column(String(200))
    status: Mapped[str] = mapped_column(String(32))
    data: Mapped[dict[str, Any]] = mapped_column(JSON)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True))


class EventRow(Base):
    """One progress event of a run, numbered from 0 for server-sent events."""

    __tablename__ = "events"

    run_id: Mapped[str] = mapped_column(ForeignKey("runs.id", ondelete="CASCADE"), primary_key=True)
    seq: Mapped[int] = mapped_column(Integer, primary_key=True)
    kind: Mapped[str] = mapped_column(String(32))
    data: Mapped[dict[str, Any]] = mapped_column(JSON)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True))


class TelemetryRow(Base):
    """One telemetry item of a step: a PNG camera frame or a JSON force series."""

    __tablename__ = "telemetry"

    run_id: Mapped[str] = mapped_column(ForeignKey("runs.id", ondelete="CASCADE"), primary_key=True)
    step: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(100), primary_key=True)
    media_type: Mapped[str] = mapped_column(String(50))
    content: Mapped[bytes] = mapped_column(LargeBinary)


class CampaignTaskRow(Base):
    """One (scenario, seed, grounding, models) task of a campaign: how it ended, where, how long."""

    __tablename__ = "campaign_tasks"
    __table_args__ = (
        UniqueConstraint("scenario_hash", "seed", "grounding", "models", name="uq_campaign_task"),
    )

    key: Mapped[str] = mapped_column(String(40), primary_key=True)
    campaign: Mapped[str] = mapped_column(String(100), index=True)
    scenario: Mapped[str] = mapped_column(String(200), index=True)
    scenario_hash: Mapped[str] = mapped_column(String(64))
    seed: Mapped[int] = mapped_column(BigInteger)
    grounding: Mapped[str] = mapped_column(String(16))
    # the weights the grounding decided with, name=sha256-prefix pairs ('' for rules and for tasks
    # stored before the column: a rerun with models runs those again)
    models: Mapped[str] = mapped_column(String(400), default="", server_default="")
    status: Mapped[str] = mapped_column(String(16), index=True)  # done | failed
    run_status: Mapped[str] = mapped_column(String(16))  # the trace's: completed, step-limit, …
    message: Mapped[str] = mapped_column(Text, default="")
    worker: Mapped[str] = mapped_column(String(200))
    steps: Mapped[int] = mapped_column(Integer, default=0)
    replans: Mapped[int] = mapped_column(Integer, default=0)
    fasteners: Mapped[int] = mapped_column(Integer, default=0)
    sim_seconds: Mapped[float] = mapped_column(Float, default=0.0)
    wall_seconds: Mapped[float] = mapped_column(Float, default=0.0)
    started_at: Mapped[datetime] = mapped_column(DateTime(timezone=True))
    finished_at: Mapped[datetime] = mapped_column(DateTime(timezone=True))
    # perception (docs/cross-validation.md): facts the next step's evidence contradicted, decided facts
    # the simulator's truth contradicted (per step), disagreements of two modalities, sensing actions
    misjudgments: Mapped[int] = mapped_column(Integer, default=0, server_default="0")
    truth_misjudgments: Mapped[int] = mapped_column(Integer, default=0, server_default="0")
    disagreements: Mapped[int] = mapped_column(Integer, default=0, server_default="0")
    sensing_actions: Mapped[int] = mapped_column(Integer, default=0, server_default="0")


class CampaignFastenerRow(Base):
    """One fastener of a campaign task: the simulator's truth (``true_*``) beside the reported end."""

    __tablename__ = "campaign_fasteners"

    task_key: Mapped[str] = mapped_column(
        ForeignKey("campaign_tasks.key", ondelete="CASCADE"), primary_key=True
    )
    fastener_id: Mapped[str] = mapped_column(String(64), primary_key=True)
    kind: Mapped[str] = mapped_column(String(16))
    size: Mapped[str] = mapped_column(String(8))
    plane: Mapped[str] = mapped_column(String(4))
    obstacle: Mapped[bool] = mapped_column(Boolean)
    true_fault: Mapped[str] = mapped_column(String(32))
    true_state: Mapped[str] = mapped_column(String(16))
    truly_removed: Mapped[bool] = mapped_column(Boolean)
    in_bin: Mapped[bool] = mapped_column(Boolean)
    sound_reachable: Mapped[bool] = mapped_column(Boolean)
    outcome: Mapped[str] = mapped_column(String(16))
    reason: Mapped[str] = mapped_column(Text)
    false_removal: Mapped[bool] = mapped_column(Boolean)
    steps: Mapped[int] = mapped_column(Integer)
    replans: Mapped[int] = mapped_column(Integer)
    reinserts: Mapped[int] = mapped_column(Integer)
    sim_seconds: Mapped[float] = mapped_column(Float)
    cycle_seconds: Mapped[float] = mapped_column(Float)


Index("ix_runs_status_created", RunRow.status, RunRow.created_at)

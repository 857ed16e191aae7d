"""Campaign tasks and their fasteners (truth beside outcome).

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-15
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None


def upgrade() -> None:
    """Create the two campaign tables."""
    op.create_table(
        "campaign_tasks",
        sa.Column("key", sa.String(40), primary_key=True),
        sa.Column("campaign", sa.String(100), nullable=False),
        sa.Column("scenario", sa.String(200), nullable=False),
        sa.Column("scenario_hash", sa.String(64), nullable=False),
        sa.Column("seed", sa.BigInteger(), nullable=False),
        sa.Column("grounding", sa.String(16), nullable=False),
        sa.Column("status", sa.String(16), nullable=False),
        sa.Column("run_status", sa.String(16), nullable=False),
        sa.Column("message", sa.Text(), nullable=False),
        sa.Column("worker", sa.String(200), nullable=False),
        sa.Column("steps", sa.Integer(), nullable=False),
        sa.Column("replans", sa.Integer(), nullable=False),
        sa.Column("fasteners", sa.Integer(), nullable=False),
        sa.Column("sim_seconds", sa.Float(), nullable=False),
        sa.Column("wall_seconds", sa.Float(), nullable=False),
        sa.Column("started_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("finished_at", sa.DateTime(timezone=True), nullable=False),
        sa.UniqueConstraint("scenario_hash", "seed", "grounding", name="uq_campaign_task"),
    )
    op.create_index("ix_campaign_tasks_campaign", "campaign_tasks", ["campaign"])
    op.create_index("ix_campaign_tasks_scenario", "campaign_tasks", ["scenario"])
    op.create_index("ix_campaign_tasks_status", "campaign_tasks", ["status"])
    op.create_table(
        "campaign_fasteners",
        sa.Column(
            "task_key",
            sa.String(40),
            sa.ForeignKey("campaign_tasks.key", ondelete="CASCADE"),
            primary_key=True,
        ),
        sa.Column("fastener_id", sa.String(64), primary_key=True),
        sa.Column("kind", sa.String(16), nullable=False),
        sa.Column("size", sa.String(8), nullable=False),
        sa.Column("plane", sa.String(4), nullable=False),
        sa.Column("obstacle", sa.Boolean(), nullable=False),
        sa.Column("true_fault", sa.String(32), nullable=False),
        sa.Column("true_state", sa.String(16), nullable=False),
        sa.Column("truly_removed", sa.Boolean(), nullable=False),
        sa.Column("in_bin", sa.Boolean(), nullable=False),
        sa.Column("sound_reachable", sa.Boolean(), nullable=False),
        sa.Column("outcome", sa.String(16), nullable=False),
        sa.Column("reason", sa.Text(), nullable=False),
        sa.Column("false_removal", sa.Boolean(), nullable=False),
        sa.Column("steps", sa.Integer(), nullable=False),
        sa.Column("replans", sa.Integer(), nullable=False),
        sa.Column("reinserts", sa.Integer(), nullable=False),
        sa.Column("sim_seconds", sa.Float(), nullable=False),
        sa.Column("cycle_seconds", sa.Float(), nullable=False),
    )


def downgrade() -> None:
    """Drop the two campaign tables."""
    op.drop_table("campaign_fasteners")
    for index in ("ix_campaign_tasks_status", "ix_campaign_tasks_scenario", "ix_campaign_tasks_campaign"):
        op.drop_index(index, table_name="campaign_tasks")
    op.drop_table("campaign_tasks")

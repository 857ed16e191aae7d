"""Campaign tasks: perception figures per run (misjudgments, against the truth, disagreements, sensing).

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-23
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0003"
down_revision = "0002"
branch_labels = None
depends_on = None

COLUMNS = ("misjudgments", "truth_misjudgments", "disagreements", "sensing_actions")


def upgrade() -> None:
    """Add the four counts to campaign_tasks (0 for tasks stored before)."""
    with op.batch_alter_table("campaign_tasks") as batch:
        for name in COLUMNS:
            batch.add_column(sa.Column(name, sa.Integer(), nullable=False, server_default="0"))


def downgrade() -> None:
    """Drop the four counts."""
    with op.batch_alter_table("campaign_tasks") as batch:
        for name in COLUMNS:
            batch.drop_column(name)

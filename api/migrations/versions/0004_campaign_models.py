"""Campaign tasks: the weights each run decided with, part of a task's identity.

Revision ID: 0004
Revises: 0003
Create Date: 2026-12-24
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0004"
down_revision = "0003"
branch_labels = None
depends_on = None

BEFORE = ("scenario_hash", "seed", "grounding")


def upgrade() -> None:
    """Add ``models`` ('' for tasks stored before) and make it part of the unique task."""
    with op.batch_alter_table("campaign_tasks") as batch:
        batch.add_column(sa.Column("models", sa.String(400), nullable=False, server_default=""))
        batch.drop_constraint("uq_campaign_task", type_="unique")
        batch.create_unique_constraint("uq_campaign_task", [*BEFORE, "models"])


def downgrade() -> None:
    """Drop ``models``; the tasks run with models go too (the old unique key cannot tell them apart)."""
    op.execute(
        "DELETE FROM campaign_fasteners WHERE task_key IN (SELECT key FROM campaign_tasks WHERE models != '')"
    )
    op.execute("DELETE FROM campaign_tasks WHERE models != ''")
    with op.batch_alter_table("campaign_tasks") as batch:
        batch.drop_constraint("uq_campaign_task", type_="unique")
        batch.create_unique_constraint("uq_campaign_task", list(BEFORE))
        batch.drop_column("models")

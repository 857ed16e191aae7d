"""Alembic environment: migrate the connection handed in, or the configured database URL."""

from __future__ import annotations

from alembic import context
from sqlalchemy import Connection, create_engine

from api.settings import Settings
from api.storage.tables import Base


def _migrate(connection: Connection) -> None:
    context.configure(connection=connection, target_metadata=Base.metadata, render_as_batch=True)
    with context.begin_transaction():
        context.run_migrations()


def run() -> None:
    """Run migrations online (alembic has no use here for offline SQL scripts)."""
    connection = context.config.attributes.get("connection")
    if connection is not None:
        _migrate(connection)
        return
    url = context.config.get_main_option("sqlalchemy.url") or Settings().database_url
    engine = create_engine(url)
    with engine.connect() as fresh:
        _migrate(fresh)
    engine.dispose()


run()

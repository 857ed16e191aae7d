"""Durable storage of runs, their steps, events and telemetry (SQLAlchemy 2, alembic migrations)."""

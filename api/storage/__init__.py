"""Durable storage of runs (steps, events, telemetry) and of campaign results (SQLAlchemy 2, alembic)."""

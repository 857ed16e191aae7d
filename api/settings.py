"""The service's one settings object, read from ``UNFASTEN_*`` environment variables or ``.env``."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Literal

from pydantic import Field, SecretStr, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict


def default_database_url() -> str:
    """Return a SQLite file in the user's data directory (nothing to start)."""
    base = Path(os.environ.get("XDG_DATA_HOME") or Path.home() / ".local" / "share")
    return f"sqlite:///{base / 'unfasten' / 'unfasten.db'}"


class Settings(BaseSettings):
    """Everything the service is configured by; passed into the app factory, never read globally."""

    model_config = SettingsConfigDict(env_prefix="UNFASTEN_", env_file=".env", extra="ignore", frozen=True)

    database_url: str = Field(default_factory=default_database_url, description="SQLAlchemy URL of the store")
    api_key: SecretStr | None = Field(default=None, description="required on mutating endpoints when set")
    protect_reads: bool = Field(
        default=False, description="require the API key on reads too (runs, events, traces, viewer)"
    )
    plan_rate_limit: float = Field(
        default=50.0, ge=0, description="plan requests a second per client (address and key); 0: no limit"
    )
    plan_rate_burst: int = Field(default=100, gt=0, description="plan requests a client may send at once")
    max_request_bytes: int = Field(default=1_048_576, gt=0, description="largest request body accepted")
    planner_time_limit: float = Field(default=30.0, gt=0, description="cap on any planner call, seconds")
    planner_workers: int = Field(default=2, gt=0, description="worker processes solving PDDL requests")
    planner_queue: int = Field(
        default=8, ge=0, description="PDDL requests waiting for a planner worker before 503"
    )
    planner_memory_mb: int | None = Field(
        default=2048, gt=0, description="address-space cap of a planner worker (RLIMIT_AS), MiB"
    )
    planner_deadline_margin: float = Field(
        default=5.0, ge=0, description="seconds past a request's time limit before its worker is killed"
    )
    max_concurrent_runs: int = Field(default=2, gt=0, description="runs executing at once in this process")
    max_queued_runs: int = Field(default=4, ge=0, description="accepted runs waiting for a worker")
    heartbeat_seconds: float = Field(
        default=5.0, gt=0, description="how often a running run proves it is alive"
    )
    page_size_limit: int = Field(default=100, gt=0, description="largest page of runs returned")
    executor: Literal["sim", "scripted"] = Field(
        default="sim", description="what runs drive: the PyBullet simulator, or the scripted test-double cell"
    )
    run_isolation: Literal["process", "thread"] = Field(
        default="process", description="each run in a child process of its own, or in a worker thread"
    )
    migrate_on_start: bool = Field(default=True, description="apply alembic migrations when the app starts")

    @model_validator(mode="after")
    def _reads_need_a_key(self) -> Settings:
        if self.protect_reads and self.api_key is None:
            raise ValueError("UNFASTEN_PROTECT_READS needs UNFASTEN_API_KEY: reads are protected by the key")
        return self

    @property
    def run_capacity(self) -> int:
        """Return how many runs may be queued or running in this process before 429."""
        return self.max_concurrent_runs + self.max_queued_runs

"""Run request and response bodies."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from api.storage.records import RunRecord, RunStatus

MAX_SCENARIO_CHARS = 200_000


class RunCreate(BaseModel):
    """A run request: a library scenario by name, or a scenario inline (YAML or JSON), and a seed."""

    model_config = ConfigDict(extra="forbid")

    scenario: str | None = Field(
        default=None, pattern=r"^[A-Za-z0-9_-]{1,100}$", description="library name, e.g. pack16"
    )
    scenario_text: str | None = Field(default=None, min_length=1, max_length=MAX_SCENARIO_CHARS)
    seed: int | None = Field(default=None, ge=0, le=2**63 - 1, description="default: the scenario's own")
    max_steps: int = Field(default=4000, ge=1, le=100_000)

    @field_validator("scenario_text")
    @classmethod
    def _no_nul(cls, text: str | None) -> str | None:
        if text is not None and "\x00" in text:
            raise ValueError("NUL characters are not accepted in a scenario")
        return text

    @model_validator(mode="after")
    def _exactly_one_scenario(self) -> RunCreate:
        if (self.scenario is None) == (self.scenario_text is None):
            raise ValueError("give exactly one of scenario (a library name) and scenario_text (inline)")
        return self


class ProgressPublic(BaseModel):
    """How far a run has come."""

    steps: int
    fasteners_total: int
    fasteners_done: int


class RunPublic(BaseModel):
    """A run's status and progress, with links to its events and trace."""

    id: str
    status: RunStatus
    scenario: str
    seed: int
    created_at: datetime
    started_at: datetime | None
    finished_at: datetime | None
    cancel_requested: bool
    progress: ProgressPublic
    reason: str
    summary: dict[str, Any] | None
    links: dict[str, str]

    @classmethod
    def of(cls, run: RunRecord) -> RunPublic:
        """Return the public view of a stored run."""
        base = f"/v1/runs/{run.id}"
        return cls(
            id=run.id,
            status=run.status,
            scenario=run.scenario,
            seed=run.seed,
            created_at=run.created_at,
            started_at=run.started_at,
            finished_at=run.finished_at,
            cancel_requested=run.cancel_requested,
            progress=ProgressPublic(
                steps=run.steps_done, fasteners_total=run.fasteners_total, fasteners_done=run.fasteners_done
            ),
            reason=run.reason,
            summary=dict(run.summary) if run.summary else None,
            links={
                "self": base,
                "events": f"{base}/events",
                "trace": f"{base}/trace",
                "telemetry": f"{base}/telemetry",
                "cancel": f"{base}/cancel",
                "viewer": f"/viewer/{run.id}",
            },
        )


class RunsPublic(BaseModel):
    """A page of runs, newest first."""

    items: list[RunPublic]
    total: int
    limit: int
    offset: int


class TelemetryEntryPublic(BaseModel):
    """One telemetry item of a run and where to fetch it."""

    step: int
    name: str
    media_type: str
    href: str

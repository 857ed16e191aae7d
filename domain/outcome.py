"""What a primitive reports: a status enum inside a frozen result, plus readings and telemetry."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum

from domain.observation import FastenerReading, ToolReading


class OutcomeStatus(StrEnum):
    """How a primitive ended."""

    SUCCEEDED = "succeeded"  # ran to its end; the effects are checked by re-grounding
    FAILED = "failed"  # could not do what it was asked (reason says why)
    LIMIT_STOP = "limit-stop"  # stopped because a force or torque limit would be exceeded
    FAULT = "fault"  # observed a fastener fault (seized, stripped): needs a person


#: the words an unfasten outcome's reason names a thread-state verdict with that the arm's axial
#: travel contradicted (docs/cross-validation.md): a disagreement of two senses inside the skill
TRAVEL_OVERRULED = "travel overruled"


@dataclass(frozen=True)
class Telemetry:
    """Sensor traces recorded during a primitive: named series and PNG images."""

    series: Mapping[str, tuple[float, ...]] = field(default_factory=dict)
    images: Mapping[str, bytes] = field(default_factory=dict)


@dataclass(frozen=True)
class Outcome:
    """The result of one dispatched action; never a symbolic state."""

    status: OutcomeStatus
    reason: str = ""
    readings: tuple[FastenerReading, ...] = ()
    tool: ToolReading | None = None
    obstacles: tuple[str, ...] | None = None
    telemetry: Telemetry = field(default_factory=Telemetry)
    sim_seconds: float = 0.0

    @property
    def ok(self) -> bool:
        """Return whether the primitive ran to its end."""
        return self.status is OutcomeStatus.SUCCEEDED

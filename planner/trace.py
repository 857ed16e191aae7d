"""The run trace: every step's state, plan, choice and why, expected vs observed, timings.

The trace is what the viewer shows, what the service stores, and what replay
tests compare. It round-trips through JSON (``Trace.model_validate_json``).
"""

from __future__ import annotations

from enum import StrEnum
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

TRACE_VERSION = 1


class RunStatus(StrEnum):
    """How a run ended (or that it has not)."""

    RUNNING = "running"
    COMPLETED = "completed"  # every fastener removed or handed over
    STEP_LIMIT = "step-limit"  # the step budget ran out first
    INTERRUPTED = "interrupted"  # the process died or the run was cancelled
    FAILED = "failed"  # a fault outside the fasteners stopped the run (backend error)


class FastenerOutcome(StrEnum):
    """What became of one fastener."""

    REMOVED = "removed"
    HANDED_OVER = "handed-over"
    PENDING = "pending"


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class FactBelief(_Frozen):
    """A grounded fact with its confidence; ``known`` is confidence ≥ threshold.

    ``source`` names the grounding that decided it (a model and its version, or a rule) when
    it is not a plain reading, and ``probabilities`` what it said of each class; a fact from a
    model that is not ``known`` is an abstention.
    """

    fact: str
    value: bool
    confidence: float
    known: bool
    source: str = ""
    probabilities: dict[str, float] = {}  # the grounding's class probabilities behind the value
    # two modalities decided the fact and said opposite things: who said what (held unknown)
    disagreement: str = ""


class PreconditionSeen(_Frozen):
    """A precondition of the chosen action as the grounded state had it."""

    fact: str
    required: bool  # True: must hold; False: must not hold
    held: bool
    confidence: float


class EffectCheck(_Frozen):
    """One PDDL effect of the dispatched action against what re-grounding observed."""

    fact: str
    expected: bool
    observed: bool
    confidence: float

    @property
    def matched(self) -> bool:
        """Return whether the observation agrees with the effect."""
        return self.expected == self.observed


class Why(_Frozen):
    """Why this action: its preconditions as seen and the goal facts it serves.

    From the plan's causal links: ``chain`` is the path of later plan actions through which it
    serves its goal fact (each consumes a fact the one before it added); ``achieved_by`` names,
    per precondition an earlier step made true, that step's index; ``sensed`` the preconditions
    a grounding decided, with its confidence; ``order`` why this fastener is the one now; and
    ``needed`` the unknown facts that made a sensing action necessary.
    """

    preconditions: list[PreconditionSeen] = Field(default_factory=list)
    serves: list[str] = Field(default_factory=list)
    summary: str = ""
    chain: list[str] = Field(default_factory=list)
    achieved_by: dict[str, int] = Field(default_factory=dict)
    sensed: list[str] = Field(default_factory=list)
    order: str = ""
    needed: list[str] = Field(default_factory=list)


class TelemetryRef(_Frozen):
    """A telemetry item recorded in a step: a series kept inline, or an image stored by name."""

    name: str
    kind: str  # "series" | "image"
    values: list[float] = Field(default_factory=list)


class TraceStep(_Frozen):
    """One iteration of ground → plan → dispatch → re-ground."""

    index: int
    sim_time: float
    state: list[FactBelief]
    plan: list[str]
    plan_changed: bool
    action: str | None
    fastener: str | None = None
    why: Why = Field(default_factory=Why)
    outcome: str = ""
    outcome_reason: str = ""
    expected: list[EffectCheck] = Field(default_factory=list)
    mismatches: list[str] = Field(default_factory=list)
    replan_cause: str = ""
    engine: str = ""
    plan_ms: float = 0.0
    dispatch_ms: float = 0.0
    sim_seconds: float = 0.0
    solver_calls: int = 0
    cache_hits: int = 0
    telemetry: list[TelemetryRef] = Field(default_factory=list)


class FastenerResult(_Frozen):
    """The end of one fastener: outcome, steps spent, sim time and the reason for a hand-over."""

    id: str
    kind: str
    size: str
    outcome: FastenerOutcome
    steps: int
    sim_seconds: float
    reason: str = ""
    position: tuple[float, float, float] | None = None  # best pose estimate (m), for the pack map


class Trace(BaseModel):
    """A whole run. Steps are appended as they happen; the summary is filled at the end."""

    model_config = ConfigDict(extra="forbid")

    version: int = TRACE_VERSION
    scenario: str = ""
    seed: int = 0
    engine: str = ""
    status: RunStatus = RunStatus.RUNNING
    steps: list[TraceStep] = Field(default_factory=list)
    fasteners: list[FastenerResult] = Field(default_factory=list)
    removed: int = 0
    handed_over: int = 0
    replans: int = 0
    # facts a model or rule grounded as known that the next step's grounding contradicted (knew the
    # opposite, or held in disagreement) although the action between did not set them: He et al.
    # 2025's "perception misjudgments" (planner/replan_loop.py misjudgments)
    misjudgments: int = 0
    # facts held unknown because two modalities decided them and disagreed (each counted when it began)
    disagreements: int = 0
    sensing_actions: int = 0  # locate, probe and explore dispatched
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0
    message: str = ""
    # the pack's drawing for the viewer's map: covers (id, centre, normal, size, m) and obstacles
    pack: dict[str, Any] = Field(default_factory=dict)

"""Plan request and response bodies: PDDL text or the service's own state JSON in, a validated plan out."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Discriminator, Field, Tag

MAX_PDDL_CHARS = 500_000


def _no_nul(text: str) -> str:
    if "\x00" in text:
        raise ValueError("NUL characters are not accepted")
    return text


PddlText = Annotated[str, Field(min_length=1, max_length=MAX_PDDL_CHARS), AfterValidator(_no_nul)]
Name = Annotated[str, Field(pattern=r"^[a-z][a-z0-9_-]{0,63}$", description="a PDDL object name, lower case")]
FactText = Annotated[
    str,
    Field(
        pattern=r"^\(?\s*[a-z][a-z0-9_-]*(\s+[a-z][a-z0-9_-]*)*\s*\)?$",
        max_length=300,
        description='a ground atom, e.g. "(located s1)"',
        examples=["(located s1)"],
    ),
]
EngineChoice = Literal["auto", "pyperplan", "fast-downward", "tamer"]


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid")


class PlanOptions(_Body):
    """How to plan: the engine (``auto`` picks one) and a time limit (capped by the service)."""

    engine: EngineChoice = "auto"
    time_limit: float | None = Field(default=None, gt=0, le=3600, description="seconds")


class PddlPlanCreate(_Body):
    """A plan request in PDDL: a domain and a problem, as text (``kind`` may be left out)."""

    kind: Literal["pddl"] = "pddl"
    domain: PddlText
    problem: PddlText
    options: PlanOptions = Field(default_factory=PlanOptions)


class BeliefCreate(_Body):
    """A fact of the state, its value and the grounding's confidence in it."""

    fact: FactText
    value: bool = True
    confidence: float = Field(default=1.0, ge=0.0, le=1.0)


class StateCreate(_Body):
    """The disassembly state: fasteners by kind, obstacles, facts with confidences, thresholds."""

    fasteners: dict[Name, Literal["screw", "nut"]] = Field(min_length=1, max_length=512)
    obstacles: list[Name] = Field(default_factory=list, max_length=512)
    facts: list[BeliefCreate | FactText] = Field(
        default_factory=list,
        max_length=20_000,
        description="true facts; a bare string is a certain true fact",
    )
    thresholds: dict[Name, float] = Field(default_factory=dict, description="confidence a predicate needs")


class StatePlanCreate(_Body):
    """A plan request on the disassembly domain, from a state; the goal defaults to every fastener done."""

    kind: Literal["state"] = "state"
    state: StateCreate
    goal: list[FactText] | None = Field(default=None, max_length=1024)
    options: PlanOptions = Field(default_factory=PlanOptions)


def plan_kind(body: Any) -> str | None:
    """Return the kind of a plan request body; without ``kind``, what its fields say.

    A body of only ``domain`` and ``problem`` (the planning.domains solver API and planutils
    server form, docs/service.md) is PDDL; one with ``state`` is a state request.
    """
    if not isinstance(body, dict):
        return getattr(body, "kind", None)
    kind = body.get("kind")
    if kind is None:
        if "domain" in body or "problem" in body:
            return "pddl"
        if "state" in body:
            return "state"
        return None
    return kind if isinstance(kind, str) else None


PlanCreate = Annotated[
    Annotated[PddlPlanCreate, Tag("pddl")] | Annotated[StatePlanCreate, Tag("state")],
    Discriminator(
        plan_kind,
        custom_error_type="plan_kind",
        custom_error_message="give kind 'pddl' (or domain and problem) or kind 'state' (and a state)",
    ),
]


class ConditionPublic(BaseModel):
    """A grounded precondition and whether it held where the action is applied."""

    condition: str
    holds: bool


class StepPublic(BaseModel):
    """One action of the plan and why it is there."""

    index: int
    action: str
    preconditions: list[ConditionPublic]
    achieves: list[str]
    serves: list[str]


class ExplanationPublic(BaseModel):
    """The per-action explanation of a plan."""

    goals: list[str]
    goals_reached: bool
    steps: list[StepPublic]


class TimingsPublic(BaseModel):
    """Where the time of the request went, in seconds."""

    read: float
    plan: float
    explain: float
    total: float


class UnreachablePublic(BaseModel):
    """Why a state's goal has no plan, by the delete relaxation of the domain."""

    goals: list[str] = Field(description="goal facts unreachable even ignoring delete effects (first 50)")
    goals_total: int
    missing: list[str] = Field(
        description="facts missing from the state that would make those goal facts reachable; "
        "empty when none on the achiever chains would"
    )
    hints: list[str] = Field(description='what the state lacks, per predicate, e.g. "no tool is mounted"')


class PlanPublic(BaseModel):
    """A validated plan (empty unless solved), the engine's status, timings and explanation."""

    status: str = Field(description="unified-planning's PlanGenerationResultStatus, lower case")
    solved: bool
    engine: str
    compilations: list[str]
    plan: list[str]
    plan_text: str = Field(
        default="",
        description="the plan as an IPC plan file: (action args) lines, then '; cost = N (unit cost)' "
        "or, for a problem with action costs, '; cost = N (general cost)'",
    )
    cost: int | float | None = Field(
        default=None,
        description="the plan's cost: the total-cost metric for action costs, else its length; "
        "null unless solved",
    )
    validated_by: str
    reason: str = ""
    unsolvable: dict[str, str] = Field(default_factory=dict, description="fasteners without a plan, and why")
    solver_calls: int = 0
    cache_hits: int = 0
    unreachable: UnreachablePublic | None = Field(
        default=None,
        description="for a state request without a plan: which goal facts cannot be reached, and why",
    )
    explanation: ExplanationPublic | None
    timings: TimingsPublic

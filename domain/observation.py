"""What sensing has told us so far: per-fastener readings that groundings turn into facts.

Primitives return readings (measurements with their uncertainty), never facts.
The loop merges them into an :class:`Observation`; ``predicates/`` grounds it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from types import MappingProxyType

from domain.evidence import ApproachEvidence, BumpEvidence, ClearanceEvidence, ContactEvidence
from domain.geometry import Pose
from domain.robot_backend import ToolName


class FastenerKind(StrEnum):
    """PDDL type of a fastener."""

    SCREW = "screw"
    NUT = "nut"


class ContactState(StrEnum):
    """Sleeve–screw contact states of the neurosymbolic paper (eq. 5–11)."""

    INIT = "init"
    SUCCESS = "success"
    PART = "part"
    LOST = "lost"


class Fault(StrEnum):
    """Why a fastener needs a person."""

    SEIZED = "seized"
    STRIPPED = "stripped"
    CROSS_THREADED = "cross-threaded"
    UNREACHABLE = "unreachable"
    BUDGET = "budget-exhausted"
    NO_PLAN = "no-plan"
    LIMIT = "safety-limit"
    BEYOND_TOOLS = "beyond-tools"  # the expected torque is beyond every tool of the rack


@dataclass(frozen=True)
class FastenerReading:
    """Everything sensed about one fastener; ``None`` means not measured yet."""

    fastener_id: str
    kind: FastenerKind
    size: str
    pose: Pose | None = None
    pose_std_mm: float | None = None
    clear_prob: float | None = None
    obstacle_probs: Mapping[str, float] = field(default_factory=dict)  # names what lies over it
    clearance_evidence: ClearanceEvidence | None = None  # the camera crop of the last locate view
    aim_error_mm: float | None = None
    sleeve_force: float | None = None
    contact_evidence: ContactEvidence | None = None  # the probe's measurements at the last contact
    # where the socket's last guarded descent onto the located head met something (until a push)
    approach_evidence: ApproachEvidence | None = None
    force_estimate: Pose | None = None
    # where search's bumps put the head against the located pose (until a new look), eq. 12
    bump_evidence: BumpEvidence | None = None
    explored_std_mm: float | None = None
    grasp_prob: float | None = None
    # the fingers slipped round this nut both ways (or after turning it): only a socket turns it
    fingers_slipped: bool = False
    travel_mm: float | None = None
    engaged_length_mm: float | None = None
    in_bin: bool = False
    fault: Fault | None = None
    fault_reason: str = ""
    handed_over: bool = False
    expected_torque: float | None = None  # N·m breakaway the drawing expects (None: not given)
    pitch_mm: float | None = None  # the drawing's thread pitch (None: the size's coarse pitch)

    def updated(self, **changes: object) -> FastenerReading:
        """Return a copy with ``changes`` applied."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]


@dataclass(frozen=True)
class ToolReading:
    """The tool changer and what the mounted tool holds."""

    mounted: ToolName
    holding: str | None = None
    holding_prob: float = 1.0
    committed_to: str | None = None


@dataclass(frozen=True)
class Observation:
    """The latest readings of every fastener and the tool, at a backend time."""

    fasteners: Mapping[str, FastenerReading]
    tool: ToolReading
    obstacles: tuple[str, ...] = ()
    time: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "fasteners", MappingProxyType(dict(self.fasteners)))

    def with_readings(self, *readings: FastenerReading) -> Observation:
        """Return a copy with these fastener readings replacing the old ones."""
        merged = dict(self.fasteners)
        for reading in readings:
            merged[reading.fastener_id] = reading
        return dataclasses.replace(self, fasteners=merged)

    def with_tool(self, tool: ToolReading) -> Observation:
        """Return a copy with a new tool reading."""
        return dataclasses.replace(self, tool=tool)

"""Ground truth of a sim world, for tests and benchmarks only (never part of ``RobotBackend``)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from primitives.backend import ToolName
from primitives.geometry import Pose
from sim.scenario import FaultKind
from sim.thread_model import ThreadState


@dataclass(frozen=True)
class FastenerTruth:
    """What is really true of one fastener."""

    fastener_id: str
    kind: str
    size: str
    pose: Pose  # head top centre, z along the outward axis
    travel_mm: float
    engaged_length_mm: float
    state: ThreadState
    fault: FaultKind
    obstacles_over: tuple[str, ...] = ()

    @property
    def removed(self) -> bool:
        """Whether the fastener is out of its thread (free, held or in the bin)."""
        return self.state in (ThreadState.FREE, ThreadState.HELD, ThreadState.IN_BIN)


@dataclass(frozen=True)
class WorldTruth:
    """Every fastener's truth, the obstacles' poses, the tool and what it holds."""

    time: float
    fasteners: Mapping[str, FastenerTruth]
    obstacles: Mapping[str, Pose]
    tool: ToolName
    tool_pose: Pose
    socket_size: str
    holding: str | None
    in_bin: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        object.__setattr__(self, "fasteners", MappingProxyType(dict(self.fasteners)))
        object.__setattr__(self, "obstacles", MappingProxyType(dict(self.obstacles)))

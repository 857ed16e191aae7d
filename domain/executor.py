"""The protocol the planner loop dispatches through, and the limits every primitive respects."""

from __future__ import annotations

from collections.abc import Set
from dataclasses import dataclass
from typing import Protocol

from domain.observation import Observation
from domain.outcome import Outcome


@dataclass(frozen=True)
class SafetyLimits:
    """Force and torque limits checked before and during dispatch."""

    tool_torque: float = 60.0  # N·m, nut-runner spindle
    contact_force: float = 80.0  # N, axial and lateral at the wrist
    grip_force: float = 120.0  # N, gripper fingers


class Executor(Protocol):
    """Runs PDDL actions on a robot and reports what sensing saw."""

    def action_names(self) -> Set[str]:
        """Return the PDDL action names this executor has a primitive for."""
        ...

    def initial_observation(self) -> Observation:
        """Sense the cell before the first plan."""
        ...

    def execute(self, action: str, args: tuple[str, ...], observation: Observation) -> Outcome:
        """Run one action with the latest observation; raise UnknownNameError for unknown names."""
        ...

    def time(self) -> float:
        """Return the backend clock in seconds."""
        ...

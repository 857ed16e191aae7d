"""The protocol the planner loop dispatches through, and the limits every primitive respects."""

from __future__ import annotations

from collections.abc import Mapping, Set
from dataclasses import dataclass, field
from typing import Protocol

from domain.observation import Observation
from domain.outcome import Outcome
from domain.tool_rack import TOOL_RACK


def _other_spindles() -> dict[str, float]:
    return {n: t.torque for n, t in TOOL_RACK.items() if t.spindle and n != "nut-runner"}


@dataclass(frozen=True)
class SafetyLimits:
    """Force and torque limits checked before and during dispatch.

    The spindle torque is per tool: ``tool_torque`` for the standard nut-runner, ``tool_torques``
    for the other spindles of the rack (their rated torques, domain/tool_rack.py).
    """

    tool_torque: float = TOOL_RACK["nut-runner"].torque  # N·m, nut-runner spindle
    contact_force: float = 80.0  # N, axial and lateral at the wrist
    grip_force: float = 120.0  # N, gripper fingers
    tool_torques: Mapping[str, float] = field(default_factory=_other_spindles)

    def torque_of(self, tool: str) -> float:
        """Return the spindle torque limit (N·m) of ``tool`` (the nut-runner's for a tool not listed)."""
        return self.tool_torques.get(str(tool), self.tool_torque)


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

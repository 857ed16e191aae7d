"""What skills measured that the readings have no field for (cover plane, protrusion, contact geometry).

One instance is shared by the skills of an executor; it is a cache of
measurements, never a symbolic state: the planner still re-grounds from readings.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field

from domain.geometry import Pose


@dataclass
class FastenerNotes:
    """Measurements about one fastener kept between skills."""

    protrusion: float | None = None  # m, head top above the cover plane (locate)
    yaw: float | None = None  # rad, hex yaw about the normal (locate / explore)
    rim_contact: Pose | None = None  # tool pose where the sleeve last touched down (insert)
    inserts: int = 0
    insert_stops: int = 0  # inserts that ended in a protective stop (their retries turn gently)
    last_sweep: tuple[float, ...] | None = None  # m, last fumble step before the sleeve dropped
    travel: float = 0.0  # m, axial travel so far (unfasten)
    angle: float = 0.0  # rad, spindle turns so far (unfasten)
    # unit push directions (world) whose stroke met a protective stop: the next push goes another way
    push_blocked: list[tuple[float, float, float]] = field(default_factory=list)
    # world points where the gripper's fingers met something that is not the nut (a cable beside
    # it): explore and grasp keep their fingers out of them
    finger_blocked: list[tuple[float, float, float]] = field(default_factory=list)
    grasp_stops: int = 0  # grasps whose open fingers came down on something (grasp)


@dataclass
class SkillMemory:
    """Notes per fastener id and the obstacles seen so far."""

    notes: defaultdict[str, FastenerNotes] = field(default_factory=lambda: defaultdict(FastenerNotes))
    obstacles: dict[str, str] = field(default_factory=dict)  # obstacle name -> fastener it lies over
    focal_px: float | None = None  # the eye-in-hand camera's focal length, from its first frame

    def of(self, fastener_id: str) -> FastenerNotes:
        """Return the notes of one fastener (created empty on first use)."""
        return self.notes[fastener_id]

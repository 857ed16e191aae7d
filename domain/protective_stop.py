"""Protective limits the cell's controller holds at every control step, and the record of a stop.

A skill arms the limits of what it is about to do (docs/safety.md: the table per skill and size,
each limit with its reason); the controller checks the wrist force, the sleeve force and the
spindle torque at its own rate while any motion, dwell or turn runs, clamps commanded speeds to
the limit, and on a breach stops the motion, stops the spindle and backs the tool off along the
measured force within one control period. The blocking command then raises
:class:`~domain.errors.ProtectiveStopError` carrying the :class:`ProtectiveStop`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass


@dataclass(frozen=True)
class ProtectiveLimits:
    """What a motion may not pass while a skill runs (SI units), and what the skill is doing."""

    force: float = 80.0  # N, magnitude of the contact force at the wrist
    sleeve: float = 80.0  # N, axial force of the nut-runner's compliant sleeve
    torque: float = 60.0  # N·m, spindle torque
    speed: float = 0.25  # m/s, tool-point speed near the work (commanded moves are clamped to it)
    skill: str = ""  # the PDDL action that armed them
    phase: str = ""  # what the skill does now: approach, touch, turn, retreat, ...
    touch_speed: float = 0.25  # m/s, the speed of designed contacts (the "touch" phase)

    def in_phase(self, phase: str) -> ProtectiveLimits:
        """Return the same limits labelled with ``phase`` (a touch moves at ``touch_speed`` at most)."""
        speed = min(self.speed, self.touch_speed) if phase == "touch" else self.speed
        return dataclasses.replace(self, phase=phase, speed=speed)


@dataclass(frozen=True)
class ProtectiveStop:
    """One breach of a protective limit and how the controller ended it.

    ``curve_t``/``curve_value`` are the monitored reading at every control step from shortly before
    the breach until the reading was back under the limit with the tool backed off.
    """

    quantity: str  # "contact force", "sleeve force" or "spindle torque"
    unit: str
    limit: float
    peak: float
    skill: str
    phase: str
    breach_time: float  # s, cell clock at the first control step above the limit
    stop_time: float  # s, first control step back under the limit after the stop
    backed_off_mm: float
    curve_t: tuple[float, ...] = ()
    curve_value: tuple[float, ...] = ()

    @property
    def ratio(self) -> float:
        """Return the peak over the limit (1.0 = at the limit)."""
        return self.peak / self.limit if self.limit > 0 else float("inf")

    @property
    def seconds_to_stop(self) -> float:
        """Return the time from the breach to the stop."""
        return self.stop_time - self.breach_time

    def describe(self) -> str:
        """Return the stop in one line, as the trace and the hand-over reason show it."""
        where = f"{self.skill} ({self.phase})" if self.phase else self.skill or "a motion"
        return (
            f"{self.quantity} {self.peak:.1f} {self.unit} above the {self.limit:g} {self.unit} limit "
            f"({self.ratio:.2f}×) during {where}; stopped {1000 * self.seconds_to_stop:.0f} ms after "
            f"the breach, backed off {self.backed_off_mm:.1f} mm"
        )

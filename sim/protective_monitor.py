"""The cell controller's protective check, run at every physics step of the PyBullet cell.

The sim's control period is its physics step (1 ms by default). Every step the monitor compares the
raw wrist contact force (the F/T reading at the controller's rate, before the 100 Hz filter the
skills read), the sleeve force and the spindle torque with the armed
:class:`~domain.protective_stop.ProtectiveLimits`; the backend then stops and backs off on the very
step a limit is passed (docs/safety.md). It also keeps the last few steps of the force, so a stop's
record shows the curve leading up to the breach, and the peak force since the last
:meth:`take_peak` for benchmarks.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from domain.protective_stop import ProtectiveLimits

HISTORY_STEPS = 30  # control steps of force kept before a breach, for the stop's curve
DRIVE_SHARE = 0.5  # the stage's drives push with at most this share of the force limit
TORQUE_MARGIN = 1.05  # spindle torque reading allowed above its limit (the motor clamps at the limit)


QUANTITIES = ("contact force", "sleeve force", "spindle torque")  # the readings kept per step


@dataclass(frozen=True)
class Breach:
    """The first monitored reading above its limit on one control step."""

    quantity: str
    unit: str
    value: float
    limit: float


class ProtectiveMonitor:
    """Armed limits, the recent force curve and the peak force, updated once per control step."""

    def __init__(self) -> None:
        self.limits = ProtectiveLimits()
        self.history: deque[tuple[float, float, float, float]] = deque(maxlen=HISTORY_STEPS)
        self._peak = 0.0

    def arm(self, limits: ProtectiveLimits) -> None:
        """Hold ``limits`` from the next control step on."""
        self.limits = limits

    @property
    def drive_force(self) -> float:
        """Return the force (N) the drives may push with under the armed limits."""
        return DRIVE_SHARE * self.limits.force

    def safe_speed(self, impact: float) -> float:
        """Return the speed (m/s) near the work at which a rigid contact stays inside the force limit.

        ``impact`` (N per m/s) is what a rigid contact met at speed v adds to the drives' force, per
        m/s, in its first control step on the carrier that moves the tool (its moving mass is stopped
        within a step): drive force plus ``impact``·v stays at the limit.
        """
        return (self.limits.force - self.drive_force) / impact

    def observe(self, t: float, force: float, sleeve: float, torque: float) -> Breach | None:
        """Record one control step's readings; return the breach if a limit is passed."""
        self.history.append((t, force, sleeve, abs(torque)))
        if force > self._peak:
            self._peak = force
        limits = self.limits
        if force > limits.force:
            return Breach("contact force", "N", force, limits.force)
        if sleeve > limits.sleeve:
            return Breach("sleeve force", "N", sleeve, limits.sleeve)
        if abs(torque) > limits.torque * TORQUE_MARGIN:
            return Breach("spindle torque", "N·m", abs(torque), limits.torque)
        return None

    def recent(self, quantity: str) -> list[tuple[float, float]]:
        """Return the kept steps' (time, reading) of ``quantity`` (a :class:`Breach` quantity)."""
        column = QUANTITIES.index(quantity) + 1
        return [(row[0], row[column]) for row in self.history]

    def take_peak(self) -> float:
        """Return the largest contact force (N) seen since the last call, and start again."""
        peak, self._peak = self._peak, 0.0
        return peak

    def state(self) -> tuple[object, ...]:
        """Monitor state for snapshots."""
        return (self.limits, tuple(self.history), self._peak)

    def restore(self, state: tuple[object, ...]) -> None:
        """Undo to a :meth:`state`."""
        limits, history, peak = state
        self.limits = limits  # type: ignore[assignment]
        self.history = deque(history, maxlen=HISTORY_STEPS)  # type: ignore[call-overload]
        self._peak = peak  # type: ignore[assignment]

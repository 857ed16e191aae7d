"""The classical thread judge: the unfasten skill's stop rules, read off the turn-off's series.

The rules of the cooperated motion (vision paper §2.3) as a :class:`~domain.thread.ThreadJudge`:
torque at the limit without rotation for :data:`SEIZE_SECONDS` → seized; the sleeve let go
(force below :data:`CONTACT_LOST_N` once the retraction exceeds the starting compression) while
torque fell with it after half a pitch of travel → free, while it still turns → stripped. It
never says cross-threaded. It answers with certainty (probability one); the learned twin in
``predicates/thread/`` answers with calibrated probabilities.
"""

from __future__ import annotations

import math

import numpy as np

from domain.evidence import ThreadEvidence
from domain.thread import THREAD_STATES, ThreadState

TICK = 0.01  # s per control cycle of the cooperated motion
SEIZE_SECONDS = 0.6  # torque at the limit this long without turning means seized
SEIZE_ANGLE = math.radians(10)
CONTACT_LOST_N = 1.5
RELEASE_MARGIN = 0.002  # m of retraction beyond the starting compression before a let-go counts
STALL_TORQUE = 0.9  # share of the torque limit that counts as at the limit
STALL_SPEED = 0.5  # rad/s below which the spindle counts as not turning


def stall_cycles(evidence: ThreadEvidence) -> int:
    """Return how many of the latest cycles were at the torque limit without turning."""
    limit = STALL_TORQUE * evidence.torque_limit
    count = 0
    for torque, speed in zip(reversed(evidence.torque), reversed(evidence.speed), strict=True):
        if torque < limit or speed >= STALL_SPEED:
            break
        count += 1
    return count


def contact_travel(evidence: ThreadEvidence) -> float:
    """Return the largest rim travel seen while the sleeve still pressed on the head (m)."""
    force = np.asarray(evidence.sleeve_force)
    travel = np.asarray(evidence.travel)[force >= CONTACT_LOST_N]
    return max(0.0, float(travel.max())) if travel.size else 0.0


def running_torque(evidence: ThreadEvidence) -> float:
    """Return the low-passed torque of the cycles in contact below the limit (N·m)."""
    running = 0.0
    limit = STALL_TORQUE * evidence.torque_limit
    for torque, force in zip(evidence.torque, evidence.sleeve_force, strict=True):
        if force >= CONTACT_LOST_N and torque < limit:
            running = 0.9 * running + 0.1 * torque
    return running


def certain(state: ThreadState) -> dict[ThreadState, float]:
    """Return the probabilities of a certain ``state``."""
    return {s: 1.0 if s is state else 0.0 for s in THREAD_STATES}


class ThreadRule:
    """The classical thread judge (the skill's rules before the learned model)."""

    name = "thread-rule"
    version = "1"

    def state(self, evidence: ThreadEvidence) -> ThreadState:
        """Return the state the rules decide after the latest cycle."""
        if not evidence.time:
            return ThreadState.TURNING
        angle = evidence.angle[-1]
        if stall_cycles(evidence) * TICK >= SEIZE_SECONDS - 1e-9 and angle < SEIZE_ANGLE:
            return ThreadState.SEIZED
        if evidence.sleeve_force[-1] >= CONTACT_LOST_N:
            return ThreadState.TURNING
        if evidence.retraction[-1] < evidence.start_compression + RELEASE_MARGIN:
            return ThreadState.TURNING
        # the sleeve let go: either the head came free (torque fell too) or it turns in place
        travel = contact_travel(evidence)
        torque = evidence.torque[-1]
        if travel >= 0.5 * evidence.pitch and torque < max(0.3 * running_torque(evidence), 0.15):
            return ThreadState.FREE
        return ThreadState.STRIPPED

    def probabilities(self, evidence: ThreadEvidence) -> dict[ThreadState, float]:
        """Return the rules' decision as certain probabilities."""
        return certain(self.state(evidence))

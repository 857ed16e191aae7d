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
#: rad in contact a stripped verdict needs: a turn, less the control cycles a window of samples may
#: miss at its ends (12.6 rad/s at 10 ms a cycle: 0.13 rad each)
WHOLE_TURN = 2 * math.pi - 0.3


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


def pressed_turn(evidence: ThreadEvidence) -> tuple[float, float]:
    """Return the angle (rad) and the rim's rise (m) over the latest turn the sleeve pressed through.

    The cooperated motion retracts at a share of the thread's speed, so a head its thread carries
    keeps the sleeve pressed and its rim rises a pitch a turn, while a stripped one stays and the
    sleeve decompresses until it lets go. Only pressed samples say where the head is.
    """
    angle, travel, force = (np.asarray(x) for x in (evidence.angle, evidence.travel, evidence.sleeve_force))
    pressed = np.flatnonzero(force >= CONTACT_LOST_N)
    if not pressed.size:
        return 0.0, 0.0
    window = pressed[angle[pressed] >= angle[pressed[-1]] - 2 * math.pi]
    first, last = window[0], window[-1]
    return float(angle[last] - angle[first]), float(travel[last] - travel[first])


def travel_contradiction(state: ThreadState, evidence: ThreadEvidence) -> str | None:
    """Return why the arm's axial travel contradicts a judge's ``state``, or None where it does not.

    Two facts of the thread that the travel alone tells (the second sense of the thread state,
    docs/cross-validation.md): a head that did not rise half a pitch while pressed has not come
    off its thread (not **free**); and **stripped**, turning without travel, needs a whole turn
    in contact that rose less than half a pitch — a rise of more is a thread carrying its head, and
    less than a turn cannot tell one from the other: the first part of a turn-off takes up the
    socket's play and the sleeve's compression before the head rises at the thread's rate (an M24
    rose 0.8 mm in its first 0.6 turn, 0.44 of its 3 mm pitch a turn). Every other state the travel
    cannot tell.
    """
    half = 0.5 * evidence.pitch
    if state is ThreadState.FREE and (risen := contact_travel(evidence)) < half:
        return f"the head rose {risen * 1000:.1f} mm, under half a pitch"
    if state is ThreadState.STRIPPED:
        turned, rise = pressed_turn(evidence)
        if turned < WHOLE_TURN:
            turned_deg = math.degrees(turned)
            return f"turned {turned_deg:.0f}° in contact, under a turn: too little to tell travel from none"
        per_turn = rise / turned * 2 * math.pi
        if per_turn >= half:
            pitch = evidence.pitch * 1000
            return f"the rim rose {per_turn * 1000:.2f} mm a turn while pressed (pitch {pitch:.2f} mm)"
    return None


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

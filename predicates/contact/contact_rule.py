"""The geometric contact rule: thresholds on the probe evidence, then naive Bayes over the states.

This is the hand-set grounding the neural contact model replaces (and the ablation it is
compared with): a lateral move is *blocked* when its force guard stopped it or the lateral
force rose by more than ΔF_h,th; the sleeve *dropped* when its force fell by more than
ΔF_v,th (neurosymbolic paper eq. 10–11); the socket is *turn-blocked* when a slow low-torque
turn did not move it either way. The expected rim offset of each state comes from the socket
and head geometry (§III.C).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from domain.evidence import ContactEvidence
from domain.observation import ContactState

STATES = (ContactState.SUCCESS, ContactState.PART, ContactState.LOST)

# P(lateral move blocked | state), P(axial force drop | state), P(low-torque turn stalls | state)
PRIORS: dict[str, Mapping[ContactState, float]] = {
    "block": {ContactState.SUCCESS: 0.3, ContactState.PART: 0.25, ContactState.LOST: 0.3},
    "drop": {ContactState.SUCCESS: 0.05, ContactState.PART: 0.5, ContactState.LOST: 0.1},
    "stall": {ContactState.SUCCESS: 0.97, ContactState.PART: 0.03, ContactState.LOST: 0.03},
}


@dataclass(frozen=True)
class ContactRule:
    """Thresholds (N, rad, m) and the per-state likelihoods of the binary probe features."""

    rise: float = 4.0  # ΔF_h,th of eq. 11
    drop: float = 4.0  # ΔF_v,th of eq. 10
    stall_angle: float = math.radians(1.0)  # a coupled socket does not turn at all; a rubbing rib slips
    height_sigma: float = 0.0012
    likelihoods: Mapping[str, Mapping[ContactState, float]] = field(default_factory=lambda: PRIORS)

    name: str = "contact-rule"
    version: str = "1"

    def features(self, e: ContactEvidence) -> tuple[tuple[bool, ...], bool, bool]:
        """Return (blocked per move, dropped, turn-blocked) from the raw evidence."""
        blocked = tuple(s or r > self.rise for s, r in zip(e.stopped, e.lateral_rise, strict=True))
        dropped = any(c < -self.drop for c in e.sleeve_change)
        turn_blocked = all(abs(a) < self.stall_angle for a in e.turn_angles)
        return blocked, dropped, turn_blocked

    def probabilities(self, e: ContactEvidence) -> dict[ContactState, float]:
        """Return P(state | evidence) over success / part / lost (naive Bayes, flat prior)."""
        blocked, dropped, turn_blocked = self.features(e)
        logs: dict[ContactState, float] = {}
        for state in STATES:
            z = (e.rim_offset - expected_offset(state, e.socket_depth, e.protrusion)) / self.height_sigma
            log = -0.5 * z * z
            p = self.likelihoods["block"][state]
            log += sum(math.log(p if b else 1.0 - p) for b in blocked)
            q = self.likelihoods["drop"][state]
            log += math.log(q if dropped else 1.0 - q)
            r = self.likelihoods["stall"][state]
            log += math.log(r if turn_blocked else 1.0 - r)
            logs[state] = log
        top = max(logs.values())
        weights = {s: math.exp(v - top) for s, v in logs.items()}
        total = sum(weights.values())
        return {s: w / total for s, w in weights.items()}


def expected_offset(state: ContactState, socket_depth: float, protrusion: float) -> float:
    """Return the rim height below the head top expected in ``state`` (m)."""
    if state is ContactState.SUCCESS:
        return -min(socket_depth, protrusion)
    if state is ContactState.PART:
        return 0.0
    return -protrusion


def decide(probs: Mapping[ContactState, float]) -> ContactState:
    """Return the most probable contact state."""
    return max(probs, key=lambda s: probs[s])

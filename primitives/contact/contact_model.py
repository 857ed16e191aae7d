"""Force-perception MDP of the sleeve–screw contact (neurosymbolic paper eq. 6–12).

Pure functions over force windows: the contact coefficient C_c (eq. 8), the
clamp coefficient C_s (eq. 9), the state transitions after insert (eq. 7),
fumble (eq. 10) and search (eq. 11), the force-based re-positioning (eq. 12),
and the active ±x/±y probe that turns its measured evidence into
probabilities over {success, part, lost}.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from domain.observation import ContactState

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ContactThresholds:
    """Window length n, noise σ and the thresholds of eq. 7–11 (forces in N)."""

    window: int = 8
    sigma_z: float = 1.5
    sigma_x: float = 1.5
    sigma_y: float = 1.5
    c_c: float = 4.0  # per window sample
    c_s: float = 4.0  # per window sample
    drop: float = 4.0  # ΔF_v,th
    rise: float = 4.0  # ΔF_h,th


def window(series: Sequence[float], n: int) -> FloatArray:
    """Return the last ``n`` samples of a force series F(n) (eq. 6)."""
    return np.asarray(series[-n:], dtype=np.float64)


def contact_coefficient(fz: Sequence[float], expected: float | Sequence[float], sigma: float) -> float:
    """Return C_c = Σ ((F_z,i − F*_z,i)/σ_c)² over the window (eq. 8)."""
    measured = np.asarray(fz, dtype=np.float64)
    return float(np.sum(((measured - np.asarray(expected, dtype=np.float64)) / sigma) ** 2))


def clamp_coefficient(
    fx: Sequence[float], fy: Sequence[float], sigma_x: float, sigma_y: float, expected: float = 0.0
) -> float:
    """Return C_s = Σ ((F_x − F*_x)/σ_x)² + ((F_y − F*_y)/σ_y)² over the window (eq. 9)."""
    x = (np.asarray(fx, dtype=np.float64) - expected) / sigma_x
    y = (np.asarray(fy, dtype=np.float64) - expected) / sigma_y
    return float(np.sum(x**2) + np.sum(y**2))


def after_insert(c_c: float, c_s: float, th: ContactThresholds, samples: int) -> ContactState:
    """Return the contact state after an insert step (eq. 7)."""
    if c_c >= th.c_c * samples:
        return ContactState.INIT
    return ContactState.SUCCESS if c_s < th.c_s * samples else ContactState.PART


def after_fumble(delta_fv: float, c_s: float, th: ContactThresholds, samples: int) -> ContactState:
    """Return the contact state after a fumble step (eq. 10): a sudden vertical drop ends it."""
    if delta_fv > -th.drop:
        return ContactState.PART
    return ContactState.SUCCESS if c_s < th.c_s * samples else ContactState.LOST


def after_search(delta_fh: float, c_s: float, th: ContactThresholds, samples: int) -> ContactState:
    """Return the contact state after a search step (eq. 11): a sudden lateral rise ends it."""
    if delta_fh < th.rise:
        return ContactState.LOST
    return ContactState.SUCCESS if c_s < th.c_s * samples else ContactState.PART


def reposition(sleeve_position: FloatArray, force: FloatArray, r_sleeve: float, r_screw: float) -> FloatArray:
    """Return the screw position t_S − (r_S + r_B)·t_F from the lateral force on the sleeve (eq. 12)."""
    direction = np.asarray(force, dtype=np.float64)
    norm = float(np.linalg.norm(direction))
    if norm < 1e-9:
        return np.asarray(sleeve_position, dtype=np.float64)
    return np.asarray(sleeve_position - (r_sleeve + r_screw) * direction / norm, dtype=np.float64)


@dataclass(frozen=True)
class ProbeEvidence:
    """What the active probe measured.

    ``rim_offset`` is the sleeve rim height at contact minus the located head top (m);
    ``blocked`` holds, for the +x, −x, +y, −y moves, whether the lateral force rose
    above threshold before the move's end; ``dropped`` whether the axial force fell
    suddenly during a move (the rim slid off the head's edge); ``turn_blocked`` whether a
    slow low-torque turn of the socket stalled (the 12-point socket holds the head's flats).
    """

    rim_offset: float
    blocked: tuple[bool, bool, bool, bool]
    dropped: bool
    turn_blocked: bool = False


@dataclass(frozen=True)
class ProbeModel:
    """Expected evidence per contact state, from the socket and head geometry (m)."""

    socket_depth: float
    protrusion: float
    height_sigma: float = 0.0012
    block_prob: Mapping[ContactState, float] | None = None
    drop_prob: Mapping[ContactState, float] | None = None
    stall_prob: Mapping[ContactState, float] | None = None

    def expected_offset(self, state: ContactState) -> float:
        """Return the rim height below the head top expected in ``state``."""
        if state is ContactState.SUCCESS:
            return -min(self.socket_depth, self.protrusion)
        if state is ContactState.PART:
            return 0.0
        return -self.protrusion

    def probabilities(self, evidence: ProbeEvidence) -> dict[ContactState, float]:
        """Return P(state | evidence) over success / part / lost (naive Bayes, flat prior)."""
        blocks = self.block_prob or _PRIORS["block"]
        drops = self.drop_prob or _PRIORS["drop"]
        stalls = self.stall_prob or _PRIORS["stall"]
        logs: dict[ContactState, float] = {}
        for state in (ContactState.SUCCESS, ContactState.PART, ContactState.LOST):
            z = (evidence.rim_offset - self.expected_offset(state)) / self.height_sigma
            log = -0.5 * z * z
            p = blocks[state]
            log += sum(math.log(p if b else 1.0 - p) for b in evidence.blocked)
            q = drops[state]
            log += math.log(q if evidence.dropped else 1.0 - q)
            r = stalls[state]
            log += math.log(r if evidence.turn_blocked else 1.0 - r)
            logs[state] = log
        top = max(logs.values())
        weights = {s: math.exp(v - top) for s, v in logs.items()}
        total = sum(weights.values())
        return {s: w / total for s, w in weights.items()}


_PRIORS: dict[str, Mapping[ContactState, float]] = {
    # P(lateral move blocked | state), P(axial force drop | state), P(low-torque turn stalls | state)
    "block": {ContactState.SUCCESS: 0.3, ContactState.PART: 0.25, ContactState.LOST: 0.3},
    "drop": {ContactState.SUCCESS: 0.05, ContactState.PART: 0.5, ContactState.LOST: 0.1},
    "stall": {ContactState.SUCCESS: 0.97, ContactState.PART: 0.03, ContactState.LOST: 0.03},
}


def decide(probs: Mapping[ContactState, float]) -> ContactState:
    """Return the most probable contact state."""
    return max(probs, key=lambda s: probs[s])

"""Force-perception MDP of the sleeve–screw contact (neurosymbolic paper eq. 6–12).

Pure functions over force windows: the contact coefficient C_c (eq. 8), the
clamp coefficient C_s (eq. 9), the state transitions after insert (eq. 7),
fumble (eq. 10) and search (eq. 11) that steer the skills, and the
force-based re-positioning (eq. 12). What the active ±x/±y probe measured is
:class:`~domain.evidence.ContactEvidence`; ``predicates/contact`` grounds it.
"""

from __future__ import annotations

from collections.abc import Sequence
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

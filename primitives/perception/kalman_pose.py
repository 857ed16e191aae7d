"""Kalman loop positioning of a static screw pose (neurosymbolic paper eq. 1–4).

The state is x̂ = (x, y, z, n_x, n_y, n_z): the centre of the head's upper
surface and its normal (eq. 1). The screw does not move, so the prediction is
the identity and only the update runs (H = I): the gain (eq. 4) weighs each new
camera measurement against the estimate (eq. 2) and shrinks the covariance
(eq. 3, in its correct form P' = (I − K H) P). The loop stops when the position
variance falls below a threshold.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass
class PoseKalman:
    """A recursive estimate of (position, normal) with its covariance."""

    state: FloatArray
    covariance: FloatArray
    updates: int = field(default=0)

    @classmethod
    def from_prior(
        cls, position: FloatArray, normal: FloatArray, position_std: float, normal_std: float
    ) -> PoseKalman:
        """Start from the drawing's nominal pose with a broad diagonal P_0."""
        state = np.concatenate([position, normal]).astype(np.float64)
        variances = np.array([position_std**2] * 3 + [normal_std**2] * 3)
        return cls(state=state, covariance=np.diag(variances))

    def update(self, measurement: FloatArray, noise: FloatArray) -> None:
        """Fuse one measurement z_k with covariance R_k (eq. 2–4, H = I)."""
        h = np.eye(6)
        innovation_cov = h @ self.covariance @ h.T + noise
        gain = self.covariance @ h.T @ np.linalg.inv(innovation_cov)
        self.state = self.state + gain @ (measurement - h @ self.state)
        self.covariance = (np.eye(6) - gain @ h) @ self.covariance
        self.covariance = 0.5 * (self.covariance + self.covariance.T)
        norm = float(np.linalg.norm(self.state[3:]))
        if norm > 1e-9:
            self.state[3:] /= norm
        self.updates += 1

    @property
    def position(self) -> FloatArray:
        """Return the estimated head-centre position."""
        return np.asarray(self.state[:3], dtype=np.float64)

    @property
    def normal(self) -> FloatArray:
        """Return the estimated unit normal."""
        return np.asarray(self.state[3:], dtype=np.float64)

    def position_std(self) -> float:
        """Return the largest standard deviation of the position (m)."""
        return float(np.sqrt(np.max(np.diag(self.covariance)[:3])))

    def converged(self, position_std: float) -> bool:
        """Return whether the stop condition holds: position std below the threshold."""
        return self.position_std() < position_std


def measurement_noise(
    planar_std: float, depth_std: float, normal_std: float, normal: FloatArray
) -> FloatArray:
    """Return R_k for a camera looking along ``-normal``: planar and depth errors in the world frame."""
    n = normal / np.linalg.norm(normal)
    position = planar_std**2 * (np.eye(3) - np.outer(n, n)) + depth_std**2 * np.outer(n, n)
    noise = np.zeros((6, 6))
    noise[:3, :3] = position
    noise[3:, 3:] = normal_std**2 * np.eye(3)
    return noise

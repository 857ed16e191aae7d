"""Wrist force/torque sensor: contact wrench on the tool, seeded white noise, 100 Hz low-pass.

The raw wrench is the sum of the contact forces the world applies to the tool body (force on
the tool, torque about the tool point), expressed in the tool frame.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from sim import frames
from sim.frames import Transform

CUTOFF_HZ = 100.0


def contact_wrench(contacts: Sequence[Any], tool: Transform) -> tuple[list[float], set[int]]:
    """Return the world-frame [fx, fy, fz, tx, ty, tz] on the tool about its point, and touched bodies."""
    w = [0.0] * 6
    touched: set[int] = set()
    px, py, pz = tool[0]
    for c in contacts:
        # bullet reports the normal on B (towards A) and the friction force along its directions on B
        n, fn = c[7], c[9]
        d1, f1, d2, f2 = c[11], c[10], c[13], c[12]
        fx = n[0] * fn - d1[0] * f1 - d2[0] * f2
        fy = n[1] * fn - d1[1] * f1 - d2[1] * f2
        fz = n[2] * fn - d1[2] * f1 - d2[2] * f2
        rx, ry, rz = c[5][0] - px, c[5][1] - py, c[5][2] - pz
        w[0] += fx
        w[1] += fy
        w[2] += fz
        w[3] += ry * fz - rz * fy
        w[4] += rz * fx - rx * fz
        w[5] += rx * fy - ry * fx
        touched.add(int(c[2]))
    return w, touched


class ForceSensor:
    """Noisy, low-passed wrist wrench updated every physics step."""

    def __init__(self, rng: np.random.Generator, force_std: float, torque_std: float, dt: float) -> None:
        self._rng = rng
        self._std = np.array([force_std] * 3 + [torque_std] * 3)
        self._alpha = dt / (dt + 1.0 / (2 * math.pi * CUTOFF_HZ))
        self.filtered = np.zeros(6)
        self.raw = np.zeros(6)

    def update(self, world_wrench: list[float], tool: Transform) -> None:
        """Feed one step's contact wrench (world frame) and filter it in the tool frame."""
        raw = np.zeros(6)
        if any(world_wrench):
            (a, b, c), (d, e, f), (g, h, i) = frames.rows(tool[1])  # world→tool is the transpose
            fx, fy, fz, tx, ty, tz = world_wrench
            raw[:] = (a * fx + d * fy + g * fz, b * fx + e * fy + h * fz, c * fx + f * fy + i * fz,
                      a * tx + d * ty + g * tz, b * tx + e * ty + h * tz, c * tx + f * ty + i * tz)
        self.raw = raw
        noisy = raw + self._rng.normal(0.0, 1.0, 6) * self._std
        self.filtered += self._alpha * (noisy - self.filtered)

    def reset(self) -> None:
        """Forget the filter history (after a teleport with nothing in contact)."""
        self.filtered = self._rng.normal(0.0, 1.0, 6) * self._std * math.sqrt(self._alpha / (2 - self._alpha))

    def force_norm(self) -> float:
        """Return |filtered force| in newtons (what a guard compares to its limit)."""
        return float(np.linalg.norm(self.filtered[:3]))

    def state(self) -> tuple[float, ...]:
        """Filter state for snapshots."""
        return tuple(float(v) for v in self.filtered)

    def restore(self, state: tuple[float, ...]) -> None:
        """Undo to a :meth:`state`."""
        self.filtered = np.array(state)

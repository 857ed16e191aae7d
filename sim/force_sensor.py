"""Wrist force/torque sensor: contact wrench on the tool, seeded white noise, 100 Hz low-pass.

The raw wrench is the sum of the contact forces the world applies to the tool body (force on
the tool, torque about the tool point), expressed in the tool frame.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from domain import frames
from domain.frames import Transform

CUTOFF_HZ = 100.0


def friction_side(c: Any) -> float:
    """Return +1 when a contact point's friction directions are on its body A, -1 when on its B.

    Bullet keeps a contact manifold with its two bodies in the order their broadphase proxies were
    made, and a collision filter call remakes the proxies of both bodies it names. pybullet turns
    the normal round to the pair asked for (on B, towards A) but reports the friction directions
    as the manifold holds them, on its first body. The friction frame is right-handed about the
    manifold's normal (dir1 × dir2 = normal, for resting and sliding contacts alike:
    tests/sim/test_contact_forces.py), so its handedness about the reported normal tells which body
    the friction forces act on (sim/backend.py top, "Contact forces").
    """
    (ax, ay, az), (bx, by, bz), (nx, ny, nz) = c[11], c[13], c[7]
    handed = nx * (ay * bz - az * by) + ny * (az * bx - ax * bz) + nz * (ax * by - ay * bx)
    return -1.0 if handed < 0.0 else 1.0


def contact_wrench(contacts: Sequence[Any], tool: Transform) -> tuple[list[float], set[int]]:
    """Return the world-frame [fx, fy, fz, tx, ty, tz] on the tool about its point, and touched bodies."""
    w = [0.0] * 6
    touched: set[int] = set()
    px, py, pz = tool[0]
    for c in contacts:
        # bullet reports the normal on B (towards A); the friction force acts on the side friction_side says
        n, fn, side = c[7], c[9], friction_side(c)
        d1, f1, d2, f2 = c[11], c[10] * side, c[13], c[12] * side
        fx = n[0] * fn + d1[0] * f1 + d2[0] * f2
        fy = n[1] * fn + d1[1] * f1 + d2[1] * f2
        fz = n[2] * fn + d1[2] * f1 + d2[2] * f2
        rx, ry, rz = c[5][0] - px, c[5][1] - py, c[5][2] - pz
        w[0] += fx
        w[1] += fy
        w[2] += fz
        w[3] += ry * fz - rz * fy
        w[4] += rz * fx - rx * fz
        w[5] += rx * fy - ry * fx
        touched.add(int(c[2]))
    return w, touched


def axial_torque(contacts: Sequence[Any], body: int, frame: Transform) -> float:
    """Torque the tool's contacts apply to ``body`` about the z axis of ``frame`` (the gripper path)."""
    (cx, cy, cz), orn = frame
    ax, ay, az = frames.z_axis(orn)
    total = 0.0
    for c in contacts:
        if c[2] != body:
            continue
        n, fn, side = c[7], c[9], friction_side(c)
        d1, f1, d2, f2 = c[11], c[10] * side, c[13], c[12] * side
        fx, fy, fz = (-d1[i] * f1 - d2[i] * f2 - n[i] * fn for i in range(3))  # on the fastener (B)
        rx, ry, rz = c[6][0] - cx, c[6][1] - cy, c[6][2] - cz
        total += ax * (ry * fz - rz * fy) + ay * (rz * fx - rx * fz) + az * (rx * fy - ry * fx)
    return total


class ForceSensor:
    """Noisy, low-passed wrist wrench updated every physics step (plain floats: this runs 1000×/s)."""

    BLOCK = 1024  # noise samples drawn at a time

    def __init__(self, rng: np.random.Generator, force_std: float, torque_std: float, dt: float) -> None:
        self._rng = rng
        self._std = (force_std,) * 3 + (torque_std,) * 3
        self._alpha = dt / (dt + 1.0 / (2 * math.pi * CUTOFF_HZ))
        self._noise: list[list[float]] = []
        self._next = 0
        self._filtered = [0.0] * 6
        self.raw = (0.0,) * 6

    def _draw(self) -> list[float]:
        if self._next >= len(self._noise):
            block = self._rng.standard_normal((self.BLOCK, 6)) * np.asarray(self._std)
            self._noise, self._next = block.tolist(), 0
        self._next += 1
        return self._noise[self._next - 1]

    def update(self, world_wrench: list[float], tool: Transform) -> None:
        """Feed one step's contact wrench (world frame) and filter it in the tool frame."""
        raw = (0.0,) * 6
        if any(world_wrench):
            (a, b, c), (d, e, f), (g, h, i) = frames.rows(tool[1])  # world→tool is the transpose
            fx, fy, fz, tx, ty, tz = world_wrench
            raw = (a * fx + d * fy + g * fz, b * fx + e * fy + h * fz, c * fx + f * fy + i * fz,
                   a * tx + d * ty + g * tz, b * tx + e * ty + h * tz, c * tx + f * ty + i * tz)
        self.raw = raw
        k, old = self._alpha, self._filtered
        self._filtered = [y + k * (r + n - y) for y, r, n in zip(old, raw, self._draw(), strict=True)]

    def reset(self) -> None:
        """Forget the filter history (after a teleport with nothing in contact)."""
        scale = math.sqrt(self._alpha / (2 - self._alpha))  # stationary std of the filtered noise
        self._filtered = [n * scale for n in self._draw()]

    @property
    def filtered(self) -> np.ndarray:
        """The filtered wrench [fx, fy, fz, tx, ty, tz] in the tool frame."""
        return np.asarray(self._filtered)

    def force_norm(self) -> float:
        """Return |filtered force| in newtons (what a guard compares to its limit)."""
        fx, fy, fz = self._filtered[:3]
        return math.sqrt(fx * fx + fy * fy + fz * fz)

    def state(self) -> tuple[object, ...]:
        """Filter and noise-stream state for snapshots."""
        return (tuple(self._filtered), self._noise, self._next)

    def restore(self, state: tuple[object, ...]) -> None:
        """Undo to a :meth:`state`."""
        filtered, noise, index = state
        self._filtered = list(filtered)  # type: ignore[call-overload]
        self._noise, self._next = noise, index  # type: ignore[assignment]

"""Nut contour from tactile probe points: Pratt circle fit and scaled ICP on a hypotrochoid (tactile paper).

Algorithm 2 first fits a circle to the contact points with Pratt's method for
the centre; the hexagon's orientation comes from registering the points to a
hypotrochoid approximation of a hexagon (eq. 10, a = 6, b = −1, d = 0.25) by a
scaled ICP (eq. 11).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def pratt_circle(points: FloatArray) -> tuple[FloatArray, float]:
    """Return the (centre, radius) of the algebraic circle fit of Pratt (1987) to (N, 2) points."""
    centre0 = points.mean(axis=0)
    x, y = (points - centre0).T
    z = x * x + y * y
    data = np.column_stack([z, x, y, np.ones_like(x)])
    moments = data.T @ data / len(points)
    constraint = np.array([[0, 0, 0, -2.0], [0, 1.0, 0, 0], [0, 0, 1.0, 0], [-2.0, 0, 0, 0]])
    values, vectors = np.linalg.eig(np.linalg.solve(constraint, moments))
    values = np.real(values)
    candidates = [i for i in range(4) if values[i] > -1e-12]
    best = min(candidates, key=lambda i: values[i]) if candidates else int(np.argmin(np.abs(values)))
    a, b, c, d = np.real(vectors[:, best])
    centre = np.array([-b / (2 * a), -c / (2 * a)])
    radius = math.sqrt(max((b * b + c * c - 4 * a * d) / (4 * a * a), 0.0))
    return centre + centre0, radius


def hypotrochoid(samples: int, a: float = 6.0, b: float = -1.0, d: float = 0.25) -> FloatArray:
    """Return ``samples`` points of the hexagon-like hypotrochoid of eq. 10, unit mean radius."""
    phi = np.linspace(0.0, 2 * math.pi, samples, endpoint=False)
    x = (a - b) * np.cos(phi) + d * np.cos((a - b) / b * phi)
    y = (a - b) * np.sin(phi) - d * np.sin((a - b) / b * phi)
    return np.column_stack([x, y]) / (a - b)


def scaled_icp(
    points: FloatArray, model: FloatArray, iterations: int = 30
) -> tuple[float, float, FloatArray]:
    """Register ``points`` onto ``model`` with rotation, scale and translation (eq. 11).

    Returns (rotation angle of the model onto the points, scale, translation).
    """
    best: tuple[float, float, float, FloatArray] | None = None
    centre = points.mean(axis=0)
    for start in np.linspace(0, math.pi / 3, 6, endpoint=False):
        angle, scale, shift = start, float(np.mean(np.linalg.norm(points - centre, axis=1))), centre.copy()
        for _ in range(iterations):
            rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
            placed = (model * scale) @ rot.T + shift
            nearest = placed[np.argmin(((points[:, None, :] - placed[None, :, :]) ** 2).sum(-1), axis=1)]
            source = (nearest - shift) @ rot / scale  # the matched model points, model frame
            angle, scale, shift = _similarity(source, points)
        rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
        placed = (model * scale) @ rot.T + shift
        error = float(np.mean(np.min(((points[:, None, :] - placed[None, :, :]) ** 2).sum(-1), axis=1)))
        if best is None or error < best[0]:
            best = (error, angle, scale, shift)
    assert best is not None
    return best[1], best[2], best[3]


def _similarity(source: FloatArray, target: FloatArray) -> tuple[float, float, FloatArray]:
    """Return the 2D similarity (angle, scale, shift) taking ``source`` onto ``target`` (Umeyama)."""
    ms, mt = source.mean(axis=0), target.mean(axis=0)
    s, t = source - ms, target - mt
    cov = t.T @ s / len(source)
    u, sig, vt = np.linalg.svd(cov)
    sign = np.diag([1.0, np.sign(np.linalg.det(u @ vt))])
    rot = u @ sign @ vt
    var = float((s**2).sum() / len(source))
    scale = float(np.trace(np.diag(sig) @ sign) / var) if var > 0 else 1.0
    shift = mt - scale * rot @ ms
    return math.atan2(rot[1, 0], rot[0, 0]), scale, shift

"""Hexagon head pose from one image: Canny, polygon approximation, robust side fits (vision paper §2.2).

The longest Canny edge around the detection is taken as the head outline; a
polygon approximation splits it into six sides; each side is fitted with a
Tukey-weighted line; adjacent lines intersect in the six vertices whose mean is
the centre (eq. 5). The yaw is the 60°-periodic circular mean of the side
directions, and the distance follows from the side length, Z = f·S_real/S_image.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

FloatArray = NDArray[np.float64]
HEX_PERIOD = math.pi / 3.0


@dataclass(frozen=True)
class HexEstimate:
    """A hexagon found in an image (pixel units); yaw is a side direction in [-π/6, π/6)."""

    centre_px: tuple[float, float]
    yaw: float
    side_px: float
    vertices_px: FloatArray
    residual_px: float

    def distance(self, side_real: float, focal_px: float) -> float:
        """Return the object distance Z = f·S_real/S_image (vision paper, monocular model)."""
        return focal_px * side_real / self.side_px


def side_from_flats(width_across_flats: float) -> float:
    """Return the side length of a regular hexagon with the given width across flats."""
    return width_across_flats / math.sqrt(3.0)


def periodic_mean(angles: FloatArray, period: float = HEX_PERIOD) -> float:
    """Return the circular mean of ``angles`` modulo ``period``, in [-period/2, period/2)."""
    scale = 2.0 * math.pi / period
    mean = math.atan2(float(np.sin(angles * scale).sum()), float(np.cos(angles * scale).sum())) / scale
    return wrap_periodic(mean, period)


def wrap_periodic(angle: float, period: float = HEX_PERIOD) -> float:
    """Wrap ``angle`` into [-period/2, period/2)."""
    return (angle + period / 2.0) % period - period / 2.0


def tukey_line(points: FloatArray, iterations: int = 8, c: float = 4.685) -> tuple[FloatArray, FloatArray]:
    """Fit a 2D line by Tukey-biweight IRLS; return (point on line, unit direction)."""
    weights = np.ones(len(points))
    centre, direction = _weighted_line(points, weights)
    for _ in range(iterations):
        normal = np.array([-direction[1], direction[0]])
        residual = (points - centre) @ normal
        scale = 1.4826 * float(np.median(np.abs(residual))) + 1e-6
        u = residual / (c * scale)
        weights = np.where(np.abs(u) < 1.0, (1.0 - u**2) ** 2, 0.0)
        if weights.sum() < 2.0:
            break
        centre, direction = _weighted_line(points, weights)
    return centre, direction


def _weighted_line(points: FloatArray, weights: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Return the weighted total-least-squares line through ``points``."""
    w = weights / weights.sum()
    centre = (points * w[:, None]).sum(axis=0)
    delta = points - centre
    cov = (delta * w[:, None]).T @ delta
    _, vectors = np.linalg.eigh(cov)
    return centre, vectors[:, 1]


def intersect(p1: FloatArray, d1: FloatArray, p2: FloatArray, d2: FloatArray) -> FloatArray | None:
    """Return the intersection of two lines given as point + direction (None if parallel)."""
    matrix = np.column_stack([d1, -d2])
    if abs(np.linalg.det(matrix)) < 1e-9:
        return None
    t = np.linalg.solve(matrix, p2 - p1)
    return np.asarray(p1 + t[0] * d1, dtype=np.float64)


def outline(gray: NDArray[np.uint8], low: int = 20, high: int = 60) -> FloatArray | None:
    """Return the longest Canny edge contour of ``gray`` as (N, 2) x/y points."""
    blurred = cv2.GaussianBlur(gray, (3, 3), 0)
    edges = cv2.Canny(blurred, low, high, L2gradient=True)
    contours, _ = cv2.findContours(edges, cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    longest = max(contours, key=lambda c: cv2.arcLength(c, closed=False))
    return np.asarray(longest.reshape(-1, 2), dtype=np.float64)


def hexagon_corners(points: FloatArray) -> FloatArray | None:
    """Approximate the convex hull of ``points`` by a hexagon; return its 6 corners or None."""
    hull = cv2.convexHull(points.astype(np.float32))
    perimeter = cv2.arcLength(hull, closed=True)
    for fraction in (0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.1):
        poly = cv2.approxPolyDP(hull, fraction * perimeter, closed=True).reshape(-1, 2)
        if len(poly) == 6:
            return np.asarray(poly, dtype=np.float64)
        if len(poly) < 6:
            return None
    return None


def side_points(points: FloatArray, a: FloatArray, b: FloatArray, trim: float = 0.2) -> FloatArray:
    """Return the contour points close to segment a-b, trimmed near its corners."""
    span = b - a
    length = float(np.linalg.norm(span))
    direction = span / length
    normal = np.array([-direction[1], direction[0]])
    along = (points - a) @ direction / length
    across = np.abs((points - a) @ normal)
    keep = (along > trim) & (along < 1.0 - trim) & (across < max(2.0, 0.12 * length))
    return points[keep]


def estimate_hex(gray: NDArray[np.uint8], low: int = 20, high: int = 60) -> HexEstimate | None:
    """Estimate the hexagon pose in ``gray`` (a crop around one head); None if no hexagon is seen."""
    points = outline(gray, low, high)
    if points is None or len(points) < 24:
        return None
    corners = hexagon_corners(points)
    if corners is None:
        return None
    return fit_sides(points, corners, gray.astype(np.float64))


def subpixel_edge(
    image: FloatArray, chunk: FloatArray, direction: FloatArray, reach: float = 3.0
) -> FloatArray:
    """Move edge points onto the mid-level crossing of the intensity profile along the side normal."""
    normal = np.array([-direction[1], direction[0]])
    offsets = np.arange(-reach, reach + 1e-9, 0.25)
    samples = chunk[:, None, :] + offsets[None, :, None] * normal[None, None, :]
    profile = ndimage.map_coordinates(image, [samples[..., 1], samples[..., 0]], order=1, mode="nearest")
    level = 0.5 * (profile[:, :3].mean(axis=1) + profile[:, -3:].mean(axis=1))
    above = profile > level[:, None]
    refined = []
    for row, flags, lvl, point in zip(profile, above, level, chunk, strict=True):
        flips = np.nonzero(flags[1:] != flags[:-1])[0]
        if len(flips) == 0:
            continue
        j = flips[np.argmin(np.abs(offsets[flips]))]
        frac = (lvl - row[j]) / (row[j + 1] - row[j]) if row[j + 1] != row[j] else 0.5
        refined.append(point + (offsets[j] + frac * 0.25) * normal)
    return np.asarray(refined, dtype=np.float64).reshape(-1, 2)


def fit_sides(points: FloatArray, corners: FloatArray, image: FloatArray | None = None) -> HexEstimate | None:
    """Fit the six sides robustly (sub-pixel if ``image`` is given), intersect them, return the estimate."""
    lines: list[tuple[FloatArray, FloatArray]] = []
    residuals: list[float] = []
    for i in range(6):
        chunk = side_points(points, corners[i], corners[(i + 1) % 6])
        if len(chunk) < 3:
            return None
        if image is not None:
            _, rough = tukey_line(chunk)
            chunk = subpixel_edge(image, chunk, rough)
            if len(chunk) < 3:
                return None
        centre, direction = tukey_line(chunk)
        normal = np.array([-direction[1], direction[0]])
        residuals.append(float(np.median(np.abs((chunk - centre) @ normal))))
        lines.append((centre, direction))
    vertices = []
    for i in range(6):
        vertex = intersect(*lines[i - 1], *lines[i])
        if vertex is None:
            return None
        vertices.append(vertex)
    verts = np.asarray(vertices)
    sides = np.linalg.norm(verts - np.roll(verts, -1, axis=0), axis=1)
    if sides.min() < 0.5 * sides.max():
        return None
    angles = np.array([math.atan2(d[1], d[0]) for _, d in lines])
    centre = verts.mean(axis=0)
    return HexEstimate(
        centre_px=(float(centre[0]), float(centre[1])),
        yaw=periodic_mean(angles),
        side_px=float(sides.mean()),
        vertices_px=verts,
        residual_px=float(np.mean(residuals)),
    )

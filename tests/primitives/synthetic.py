"""Synthetic images and point clouds for the primitives' algorithm tests (no simulator)."""

from __future__ import annotations

import math

import cv2
import numpy as np
from numpy.typing import NDArray


def hexagon_vertices(cx: float, cy: float, side: float, yaw: float) -> NDArray[np.float64]:
    """Vertices of a regular hexagon whose sides point along yaw + k·60°."""
    # a side direction of yaw means the vertices sit at yaw + 90° ± 30° + k·60°
    start = yaw + math.pi / 2 + math.pi / 6
    return np.array(
        [
            [cx + side * math.cos(start + i * math.pi / 3), cy + side * math.sin(start + i * math.pi / 3)]
            for i in range(6)
        ]
    )


def render_polygon(
    shape: tuple[int, int],
    vertices: NDArray[np.float64],
    inside: float,
    outside: float,
    *,
    noise: float = 0.0,
    rng: np.random.Generator | None = None,
    ss: int = 8,
) -> NDArray[np.uint8]:
    """Render a polygon with exact area coverage (supersampled, pixel centres at integers)."""
    h, w = shape
    big = np.zeros((h * ss, w * ss), np.uint8)
    scaled = (vertices * ss + (ss - 1) / 2) * 16
    cv2.fillPoly(big, [np.round(scaled).astype(np.int32)], 255, shift=4)
    cover = big.reshape(h, ss, w, ss).mean(axis=(1, 3)) / 255.0
    img = outside + (inside - outside) * cover
    if noise and rng is not None:
        img = img + rng.normal(0.0, noise, img.shape)
    return np.clip(np.round(img), 0, 255).astype(np.uint8)

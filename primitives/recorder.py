"""Telemetry a primitive records while it runs: named sample series and PNG camera frames."""

from __future__ import annotations

from collections import defaultdict

import cv2
import numpy as np

from domain.geometry import CameraFrame
from domain.outcome import Telemetry


class Recorder:
    """Collects sensor samples during one primitive run and freezes them into :class:`Telemetry`."""

    def __init__(self, max_images: int = 2) -> None:
        self._series: defaultdict[str, list[float]] = defaultdict(list)
        self._images: dict[str, bytes] = {}
        self._max_images = max_images

    def sample(self, **values: float) -> None:
        """Append one sample to each named series."""
        for name, value in values.items():
            self._series[name].append(float(value))

    def image(self, name: str, frame: CameraFrame) -> None:
        """Store ``frame``'s RGB image as PNG (at most ``max_images`` per run)."""
        if len(self._images) >= self._max_images and name not in self._images:
            return
        self._images[name] = png(frame)

    def series(self, name: str) -> list[float]:
        """Return the samples recorded so far under ``name``."""
        return list(self._series.get(name, []))

    def telemetry(self) -> Telemetry:
        """Return the recorded telemetry as frozen data."""
        return Telemetry(series={k: tuple(v) for k, v in self._series.items()}, images=dict(self._images))


def png(frame: CameraFrame) -> bytes:
    """Encode a frame's RGB image as PNG bytes."""
    ok, data = cv2.imencode(".png", cv2.cvtColor(np.ascontiguousarray(frame.rgb), cv2.COLOR_RGB2BGR))
    return bytes(data.tobytes()) if ok else b""

"""The trained fastener detector behind ``domain.detection.ScrewDetector``, and its loader.

Decoding follows CenterNet ("Objects as Points", Zhou et al. 2019, §4): a peak is a cell whose
heatmap logit is the largest of its 3×3 neighbourhood; its centre is the cell plus the regressed
offset, its box the regressed width and height. The peak logit divided by the card's temperature
gives the calibrated probability that a head is there. Heads whose size is not within
``size_tolerance`` of the expected width across flats are dropped, as the classical twin does.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from numpy.typing import NDArray

from domain.detection import Box, Detection
from domain.geometry import CameraFrame
from domain.iso_hex import ISO_SIZES
from predicates.detector.detection_metrics import FloatBox
from predicates.detector.fastener_net import KINDS, NAME, STRIDE, FastenerNet, features, fused, weights_path
from predicates.inference_threads import pin_inference_threads
from predicates.model_card import WEIGHTS_DIR, ModelCard

HEX_BOX = 1.1  # √(w·h) of a hexagon's axis-aligned box over its width across flats: 1.075–1.115 with yaw
MAX_PEAKS = 16


def flats_of(width: float, height: float) -> float:
    """Return the width across flats (px) of a head with an axis-aligned box of ``width`` × ``height``."""
    return math.sqrt(max(width, 0.0) * max(height, 0.0)) / HEX_BOX


@dataclass(frozen=True)
class Peak:
    """One heatmap peak: centre and box size in frame pixels (unclipped), calibrated score, kind."""

    u: float
    v: float
    width: float
    height: float
    score: float
    kind: str

    @property
    def flats(self) -> float:
        """Return the width across flats the box implies (px)."""
        return flats_of(self.width, self.height)

    def scaled(self, flats_px: float) -> Peak:
        """Return the peak with its box scaled to ``flats_px`` across flats, its aspect kept."""
        factor = flats_px / max(self.flats, 1e-6)
        return dataclasses.replace(self, width=self.width * factor, height=self.height * factor)

    def detection(self, shape: tuple[int, ...]) -> Detection:
        """Return the detection, its box clipped to a frame of ``shape`` (rows, columns)."""
        rows, cols = shape[0], shape[1]
        # integer box in the classical detector's convention: first pixel to one past the last
        box = (
            int(np.clip(round(self.u - self.width / 2 + 0.5), 0, cols)),
            int(np.clip(round(self.v - self.height / 2 + 0.5), 0, rows)),
            int(np.clip(round(self.u + self.width / 2 + 0.5), 0, cols)),
            int(np.clip(round(self.v + self.height / 2 + 0.5), 0, rows)),
        )
        return Detection(box=box, centre_px=(self.u, self.v), score=self.score, label=self.kind)


class NeuralDetector:
    """Finds screw heads and nuts with the centre-heatmap net (one CPU thread per call)."""

    def __init__(
        self,
        model: FastenerNet,
        temperature: float,
        version: str,
        min_score: float = 0.05,
        size_tolerance: float = 0.45,
    ) -> None:
        self.model = model.eval()
        self._inference = fused(self.model)  # the same maps, without the batch norms' cost
        self.temperature = temperature
        self.version = version
        self.min_score = min_score
        self.size_tolerance = size_tolerance
        self.name = NAME

    def detect(self, frame: CameraFrame, expected_flats_px: float) -> tuple[Detection, ...]:
        """Return heads about ``expected_flats_px`` wide across flats, best first."""
        peaks = self.peaks(torch.from_numpy(features(frame)))
        return self.select(peaks, expected_flats_px, frame.depth.shape)

    def detect_all(self, frame: CameraFrame) -> tuple[Detection, ...]:
        """Return every head the net sees in ``frame``, whatever its size, best first."""
        shape = frame.depth.shape
        return tuple(p.detection(shape) for p in self.peaks(torch.from_numpy(features(frame))))

    def peaks(self, image: torch.Tensor) -> tuple[Peak, ...]:
        """Return the peaks of one input image (3, H/2, W/2), best first."""
        with torch.inference_mode():
            maps = self._inference(image[None])[0]
        return decode(maps, self.temperature, self.min_score)

    def select(
        self, peaks: Sequence[Peak], expected_flats_px: float, shape: tuple[int, ...]
    ) -> tuple[Detection, ...]:
        """Return the peaks whose size is within tolerance of ``expected_flats_px`` as detections."""
        low, high = 1.0 - self.size_tolerance, 1.0 + self.size_tolerance
        return tuple(p.detection(shape) for p in peaks if low < p.flats / max(expected_flats_px, 1e-6) < high)


def size_class(frame: CameraFrame, detection: Detection) -> str | None:
    """Return the ISO size whose width across flats best matches the detection's box at its depth.

    The metric width is Z·S_image/f (the vision paper's pinhole relation) with Z the median
    depth of the box's central third; None when that part of the box has no depth.
    """
    x0, y0, x1, y1 = detection.box
    u, v = detection.centre_px
    rx, ry = max(1, (x1 - x0) // 6), max(1, (y1 - y0) // 6)
    patch = frame.depth[max(0, int(v) - ry) : int(v) + ry + 1, max(0, int(u) - rx) : int(u) + rx + 1]
    valid = patch[patch > 0]
    if valid.size == 0:
        return None
    f = 0.5 * (frame.intrinsics.fx + frame.intrinsics.fy)
    flats = flats_of(x1 - x0, y1 - y0) * float(np.median(valid)) / f
    return min(ISO_SIZES, key=lambda name: abs(math.log(ISO_SIZES[name].s / flats)))


def pixel_box(box: Box) -> FloatBox:
    """Return an integer box (first pixel, one past the last) in continuous pixel coordinates."""
    return (box[0] - 0.5, box[1] - 0.5, box[2] - 0.5, box[3] - 0.5)


def decode(maps: torch.Tensor, temperature: float, min_score: float) -> tuple[Peak, ...]:
    """Turn one frame's raw output maps (OUTPUTS, h, w) into peaks scoring above ``min_score``."""
    logits, kind = maps[: len(KINDS)].max(dim=0)
    pooled = torch.nn.functional.max_pool2d(logits[None, None], 3, stride=1, padding=1)[0, 0]
    floor = temperature * math.log(min_score / (1.0 - min_score))
    peaks = (logits == pooled) & (logits > floor)
    ys, xs = torch.nonzero(peaks, as_tuple=True)
    if len(ys) == 0:
        return ()
    order = torch.argsort(logits[ys, xs], descending=True)[:MAX_PEAKS]
    ys, xs = ys[order], xs[order]
    cells = maps[:, ys, xs].numpy().astype(np.float64)
    kinds = kind[ys, xs].tolist()
    return tuple(
        _peak(cells[:, k], int(xs[k]), int(ys[k]), int(kinds[k]), temperature) for k in range(len(kinds))
    )


def _peak(cell: NDArray[np.float64], x: int, y: int, kind: int, temperature: float) -> Peak:
    """Return the peak of one cell: centre from the cell and its offset, box size, calibrated score."""
    u = (x + float(cell[len(KINDS)])) * STRIDE
    v = (y + float(cell[len(KINDS) + 1])) * STRIDE
    w, h = (math.exp(float(np.clip(c, 0.0, 5.0))) for c in cell[len(KINDS) + 2 :])
    score = 1.0 / (1.0 + math.exp(-float(cell[kind]) / temperature))
    return Peak(u, v, w, h, score, KINDS[kind])


def load_fastener_detector(directory: Path = WEIGHTS_DIR) -> NeuralDetector:
    """Load the shipped weights with the temperature of their card."""
    pin_inference_threads()
    card = ModelCard.read(NAME, directory)
    model = FastenerNet()
    model.load_state_dict(torch.load(weights_path(directory), weights_only=True))
    return NeuralDetector(model, card.temperature, card.version)

"""The clearance model: a small CNN over the RGB-D crop around a head, temperature-calibrated.

Input: five 32×32 channels from :class:`~domain.evidence.ClearanceEvidence` (height above the
found head top and above the expected one in cm, the depth holes, the grey level normalised
per crop against lighting, the tool footprint less a nut's stud) and four scalars (the
measured obstruction, whether the head was found, the found head's depth offset, the stud
radius). Three 3×3 conv blocks, then an MLP to the
logits of clear / obstructed; the logits are divided by the temperature fitted on the
validation split (predicates/calibration.py). A "clear" answer abstains below
``clear_threshold``, chosen on the validation split so that an obstructed head is almost never
grounded clear (a falsely clear head sends the tool into a cable).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn

from domain.evidence import CLEARANCE_CROP, HEIGHT_STEP, HOLE, ClearanceEvidence
from predicates.inference_threads import pin_inference_threads
from predicates.model_card import WEIGHTS_DIR, ModelCard

NAME = "target-clear"
CLASSES = ("clear", "obstructed")
CHANNELS, SCALARS = 5, 4


def _footprint(evidence: ClearanceEvidence) -> NDArray[np.float32]:
    """Return the footprint mask (less the stud) in crop cells."""
    steps = ((np.arange(CLEARANCE_CROP) + 0.5) / CLEARANCE_CROP * 2.0 - 1.0) * evidence.half_width
    x, y = np.meshgrid(steps, steps)
    r2 = x * x + y * y
    return ((r2 <= evidence.footprint_radius**2) & (r2 > evidence.stud_radius**2)).astype(np.float32)


def features(evidence: ClearanceEvidence) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Return the (channels, H, W) image and the scalar inputs of one evidence item."""
    codes = np.frombuffer(evidence.height, dtype=np.int8).reshape(CLEARANCE_CROP, CLEARANCE_CROP)
    hole = codes == HOLE
    height = np.where(hole, 0.0, np.clip(codes.astype(np.float32) * HEIGHT_STEP * 100.0, -3.0, 5.0))
    grey = np.frombuffer(evidence.grey, dtype=np.uint8).reshape(CLEARANCE_CROP, CLEARANCE_CROP)
    g = grey.astype(np.float32)
    g = (g - g.mean()) / (g.std() + 8.0)
    # the same heights above the *expected* head top: a block the detector took for the head shows
    expected = np.where(
        hole, 0.0, np.clip(codes * HEIGHT_STEP * 100.0 + evidence.depth_offset * 100.0, -3.0, 5.0)
    )
    image = np.stack([height, expected, hole.astype(np.float32), g, _footprint(evidence)]).astype(np.float32)
    scalars = np.array(
        [
            evidence.obstruction * 4.0,
            float(evidence.head_found),
            float(np.clip(evidence.depth_offset * 100.0, -3.0, 3.0)),
            evidence.stud_radius * 100.0,
        ],
        dtype=np.float32,
    )
    return image, scalars


def batch(items: Sequence[ClearanceEvidence]) -> tuple[torch.Tensor, torch.Tensor]:
    """Return the stacked image and scalar tensors of several evidence items."""
    pairs = [features(e) for e in items]
    images = torch.from_numpy(np.stack([p[0] for p in pairs]))
    scalars = torch.from_numpy(np.stack([p[1] for p in pairs]))
    return images, scalars


class ClearanceNet(nn.Module):
    """Three conv blocks over the crop, then an MLP with the scalars to clear / obstructed logits."""

    def __init__(self, width: int = 16) -> None:
        super().__init__()
        self.conv = nn.Sequential(
            nn.Conv2d(CHANNELS, width, 3, padding=1),
            nn.ReLU(),
            nn.MaxPool2d(2),
            nn.Conv2d(width, 2 * width, 3, padding=1),
            nn.ReLU(),
            nn.MaxPool2d(2),
            nn.Conv2d(2 * width, 2 * width, 3, padding=1),
            nn.ReLU(),
            nn.MaxPool2d(2),
        )
        cells = (CLEARANCE_CROP // 8) ** 2 * 2 * width
        self.head = nn.Sequential(nn.Linear(cells + SCALARS, 64), nn.ReLU(), nn.Linear(64, len(CLASSES)))

    def forward(self, images: torch.Tensor, scalars: torch.Tensor) -> torch.Tensor:
        """Return the uncalibrated logits (batch, 2)."""
        x = self.conv(images).flatten(1)
        return torch.as_tensor(self.head(torch.cat([x, scalars], dim=1)))


class NeuralClearance:
    """The trained model behind the clearance-classifier protocol (one CPU thread per call)."""

    def __init__(self, model: ClearanceNet, temperature: float, clear_threshold: float, version: str) -> None:
        self.model = model.eval()
        self.temperature = temperature
        self.clear_threshold = clear_threshold
        self.name = NAME
        self.version = version

    def clear_probability(self, evidence: ClearanceEvidence) -> float:
        """Return the calibrated P(clear | evidence)."""
        return float(self.clear_probabilities([evidence])[0])

    def clear_probabilities(self, items: Sequence[ClearanceEvidence]) -> NDArray[np.float64]:
        """Return the calibrated P(clear) of several evidence items at once."""
        images, scalars = batch(items)
        with torch.inference_mode():
            logits = self.model(images, scalars) / self.temperature
        return np.asarray(torch.softmax(logits, dim=1)[:, 0].double().numpy(), dtype=np.float64)


def weights_path(directory: Path = WEIGHTS_DIR) -> Path:
    """Return where the shipped weights are."""
    return directory / f"{NAME}.pt"


def load_clearance_net(directory: Path = WEIGHTS_DIR) -> NeuralClearance:
    """Load the shipped weights with the temperature and the abstention threshold of their card."""
    pin_inference_threads()
    card = ModelCard.read(NAME, directory)
    model = ClearanceNet()
    model.load_state_dict(torch.load(directory / card.weights_file, weights_only=True))
    threshold = card.metrics.get("clear_threshold", 0.8)
    return NeuralClearance(model, card.temperature, threshold, card.version)

"""The neural contact-state grounding: a small torch model over the probe evidence and the force window.

Two branches (neurosymbolic paper eq. 5–11 give the quantities, the model learns the boundaries):
a 1-D CNN over the force window F(n) of eq. 6 (sleeve force and lateral wrist forces, masked
when the skill held no window), and the probe features normalised with the geometry: the rim
offset relative to each state's expected offset
(:func:`~predicates.contact.contact_rule.expected_offset`), the lateral rises, guard stops and
sleeve-force changes of the four ±x/±y moves, the two turn-test angles, and the geometric rule's
log posterior (the model learns its corrections). An MLP over both gives logits over success /
part / lost; dividing them by the card's temperature (fitted on a validation split, never below
1) calibrates the confidence.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn

from domain.evidence import ContactEvidence
from domain.observation import ContactState
from predicates.contact.contact_rule import STATES, ContactRule, expected_offset
from predicates.inference_threads import pin_inference_threads
from predicates.model_card import WEIGHTS_DIR, ModelCard

NAME = "contact-state"
WINDOW = 8  # samples of F(n) the CNN sees (the skills hold ContactThresholds.window = 8)
PROBE_FEATURES = 30
RULE = ContactRule()  # its naive-Bayes log posterior is one input: the model learns corrections
CHANNELS = 3  # sleeve force, lateral fx, fy
CONTACT_FORCE = 10.0  # N, F*_z the window is held at
MM = 1000.0


def probe_features(e: ContactEvidence) -> NDArray[np.float32]:
    """Return the probe evidence as a fixed-size vector, lengths relative to the head's geometry."""
    rel = [(e.rim_offset - expected_offset(s, e.socket_depth, e.protrusion)) * MM for s in STATES]
    scale = max(e.protrusion, 1e-3)
    turns = [math.degrees(a) / 30.0 for a in e.turn_angles]
    rule = RULE.probabilities(e)
    values = [
        *(float(np.clip(r, -20.0, 20.0)) for r in rel),
        e.rim_offset / scale,
        e.socket_depth * MM / 10.0,
        e.protrusion * MM / 10.0,
        *(math.asinh(r / 2.0) / 3.0 for r in e.lateral_rise),
        *(1.0 if s else 0.0 for s in e.stopped),
        *(math.asinh(c) / 3.0 for c in e.sleeve_change),
        *turns,
        max(abs(t) for t in turns),
        math.log10(max(abs(t) for t in e.turn_angles) + 1e-4),
        e.rim_offset * MM / 10.0,
        *(min(r * r, 25.0) / 25.0 for r in rel),
        *(max(math.log(max(rule[s], 1e-12)), -20.0) / 20.0 for s in STATES),
        1.0 if e.window_fz else 0.0,
    ]
    return np.asarray(values, dtype=np.float32)


def window_tensor(e: ContactEvidence) -> NDArray[np.float32]:
    """Return the force window as (CHANNELS, WINDOW), the last samples, zeros when there is none."""
    out = np.zeros((CHANNELS, WINDOW), dtype=np.float32)
    n = min(len(e.window_fz), len(e.window_fx), len(e.window_fy), WINDOW)
    if n == 0:
        return out
    out[0, -n:] = (np.asarray(e.window_fz[-n:]) - CONTACT_FORCE) / 5.0
    out[1, -n:] = np.asarray(e.window_fx[-n:]) / 3.0
    out[2, -n:] = np.asarray(e.window_fy[-n:]) / 3.0
    return out


class ContactNet(nn.Module):
    """CNN over the window (masked when empty) and MLP over the probe features → logits."""

    mean: torch.Tensor  # buffers: the training split's feature mean and std
    std: torch.Tensor

    def __init__(self, hidden: int = 48, conv: int = 8) -> None:
        super().__init__()
        self.conv = nn.Sequential(
            nn.Conv1d(CHANNELS, conv, 3, padding=1), nn.ReLU(), nn.Conv1d(conv, conv, 3, padding=1), nn.ReLU()
        )
        self.mlp = nn.Sequential(
            nn.Linear(PROBE_FEATURES + 2 * conv, hidden), nn.ReLU(),
            nn.Linear(hidden, hidden), nn.ReLU(),
            nn.Linear(hidden, len(STATES)),
        )
        self.register_buffer("mean", torch.zeros(PROBE_FEATURES))
        self.register_buffer("std", torch.ones(PROBE_FEATURES))

    def forward(self, probe: torch.Tensor, window: torch.Tensor) -> torch.Tensor:
        """Return logits (batch, 3) for probe features (batch, F) and windows (batch, C, W)."""
        mask = probe[:, PROBE_FEATURES - 1 :]  # the window-present flag, unscaled
        h = self.conv(window)
        pooled = torch.cat([h.mean(dim=2), h.amax(dim=2)], dim=1) * mask
        x = (probe - self.mean) / self.std
        return self.mlp(torch.cat([x, pooled], dim=1))  # type: ignore[no-any-return]


def batch(evidence: list[ContactEvidence]) -> tuple[torch.Tensor, torch.Tensor]:
    """Return the probe features and windows of ``evidence`` as tensors."""
    probe = torch.from_numpy(np.stack([probe_features(e) for e in evidence]))
    window = torch.from_numpy(np.stack([window_tensor(e) for e in evidence]))
    return probe, window


class ContactNetClassifier:
    """The trained model behind the ``ContactClassifier`` protocol (calibrated by its temperature)."""

    name = "contact-net"

    def __init__(self, model: ContactNet, temperature: float, version: str) -> None:
        self.model = model.eval()
        self.temperature = temperature
        self.version = version

    def probabilities(self, evidence: ContactEvidence) -> dict[ContactState, float]:
        """Return the calibrated P(state | evidence) over success / part / lost."""
        probe = torch.from_numpy(probe_features(evidence)).unsqueeze(0)
        window = torch.from_numpy(window_tensor(evidence)).unsqueeze(0)
        with torch.inference_mode():
            p = torch.softmax(self.model(probe, window)[0] / self.temperature, dim=0).tolist()
        return {s: float(v) for s, v in zip(STATES, p, strict=True)}


def load_contact_net(directory: Path = WEIGHTS_DIR) -> ContactNetClassifier:
    """Load the shipped weights and card (version, temperature) of the contact-state model."""
    pin_inference_threads()
    card = ModelCard.read(NAME, directory)
    model = ContactNet()
    state = torch.load(directory / card.weights_file, map_location="cpu", weights_only=True)
    model.load_state_dict(state)
    return ContactNetClassifier(model, card.temperature, card.version)

"""The neural thread judge: a small torch model over the turn-off's torque, angle and travel series.

What the vision paper's Fig. 23 plots (spindle torque against angle through breakaway, running
and release), read by two branches. A 1-D CNN over the latest :data:`WINDOW` control cycles:
torque relative to the limit and to the size's nominal breakaway, spindle speed, angle and rim
travel relative to the latest sample (in turns and pitches), and sleeve force. Scalar features
of the whole series so far: time, turns, travel in pitches and the turns without travel (the
cooperated motion's v_r = ω/360·P predicts one pitch of travel per turn), the running torque
relative to the nominal breakaway (cross-threading runs several times higher), how long the
torque has held the limit without rotation, the sleeve's force and unloading, the size, pitch
and limit. An MLP over both gives logits over :data:`~domain.thread.THREAD_STATES`; dividing them
by the card's temperature (fitted on a validation split, never below 1) calibrates them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn

from domain.evidence import ThreadEvidence
from domain.thread import THREAD_STATES, ThreadState
from predicates.inference_threads import pin_inference_threads
from predicates.model_card import WEIGHTS_DIR, ModelCard

NAME = "thread-state"
WINDOW = 24  # control cycles the CNN sees (0.24 s at the skill's 10 ms cycle)
CHANNELS = 7  # torque/limit, torque/nominal, speed, Δangle, Δtravel, sleeve force, present mask
FEATURES = 22
OMEGA = 12.57  # rad/s, the nut-runner's unfastening speed (cell configuration)
STALL_SHARE = 0.9  # share of the limit that counts as holding it
RECENT = 10  # cycles the running torque and speed are averaged over


def nominal_torque(size: str) -> float:
    """Return the size's scale of tightening torque, 0.03·d³ N·m for d in mm (≈ ISO 898 8.8 breakaway)."""
    d = float(size[1:])
    return 0.03 * d**3


def _series(e: ThreadEvidence) -> tuple[NDArray[np.float64], ...]:
    return tuple(np.asarray(x, dtype=np.float64) for x in
                 (e.time, e.angle, e.torque, e.speed, e.travel, e.sleeve_force, e.retraction))


def _stall_seconds(time: NDArray[np.float64], torque: NDArray[np.float64], limit: float) -> float:
    """Return how long the torque has held the limit up to the latest sample (0 if it does not now)."""
    below = np.flatnonzero(torque < STALL_SHARE * limit)
    first = int(below[-1]) + 1 if below.size else 0
    if first >= len(time):
        return 0.0
    return float(time[-1] - time[first]) + 0.01


def features(e: ThreadEvidence) -> NDArray[np.float32]:
    """Return the scalar features of the series so far (zeros before the first sample)."""
    if not e.time:
        return np.zeros(FEATURES, dtype=np.float32)
    t, angle, torque, speed, travel, force, retraction = _series(e)
    scale = nominal_torque(e.size)
    pitch = e.pitch
    turns = angle[-1] / (2 * math.pi)
    pitches = travel[-1] / pitch
    moving = np.flatnonzero(speed > 0.3 * OMEGA)
    since_moving = (angle[-1] - angle[moving[0]]) / (2 * math.pi) if moving.size else 0.0
    recent = torque[-RECENT:]
    running = float(np.median(recent))
    peak_travel = float(travel.max())
    values = [
        t[-1] / 2.0,
        float(np.clip(turns, -1.0, 20.0)) / 5.0,
        float(np.clip(pitches, -5.0, 20.0)) / 5.0,
        float(np.clip(turns - pitches, -5.0, 10.0)) / 2.0,
        float(np.clip(since_moving, 0.0, 20.0)) / 2.0,
        float(np.clip(since_moving - (peak_travel - travel[0]) / pitch, -5.0, 10.0)) / 2.0,
        torque[-1] / e.torque_limit,
        running / e.torque_limit,
        math.log(max(running, 1e-3) / scale) / 3.0,
        math.log(max(float(torque.max()), 1e-3) / scale) / 3.0,
        min(_stall_seconds(t, torque, e.torque_limit), 2.0) / 0.3,
        float(speed[-RECENT:].mean()) / OMEGA,
        force[-1] / 10.0,
        (force[-1] - force[0]) / 10.0,
        float(force[-RECENT:].min()) / 10.0,
        (retraction[-1] - (travel[-1] - travel[0])) * 1000 / 5.0,
        (travel[-1] - peak_travel) * 1000 / 2.0,
        torque[-1] / max(float(np.median(torque[-3 * RECENT :])), 1e-2),
        math.log(e.torque_limit / scale) / 3.0,
        float(e.size[1:]) / 20.0,
        pitch * 1000 / 2.5,
        e.start_compression * 1000 / 5.0,
    ]
    return np.asarray(values, dtype=np.float32)


def window(e: ThreadEvidence) -> NDArray[np.float32]:
    """Return the latest cycles as (CHANNELS, WINDOW), padded at the start with the first sample."""
    out = np.zeros((CHANNELS, WINDOW), dtype=np.float32)
    if not e.time:
        return out
    _, angle, torque, speed, travel, force, _ = (x[-WINDOW:] for x in _series(e))
    n = len(angle)
    pad = WINDOW - n
    scale = nominal_torque(e.size)
    rows = (
        torque / e.torque_limit,
        np.clip(torque / scale, 0.0, 4.0),
        speed / OMEGA,
        (angle - angle[-1]) / (2 * math.pi),
        (travel - travel[-1]) / e.pitch,
        force / 10.0,
        np.ones(n),
    )
    for c, row in enumerate(rows):
        out[c, pad:] = row
        if pad and c < CHANNELS - 1:
            out[c, :pad] = row[0]
    return out


class ThreadNet(nn.Module):
    """CNN over the latest cycles and MLP over the series features → logits over the thread states."""

    mean: torch.Tensor  # buffers: the training split's feature mean and std
    std: torch.Tensor

    def __init__(self, hidden: int = 64, conv: int = 16) -> None:
        super().__init__()
        self.conv = nn.Sequential(
            nn.Conv1d(CHANNELS, conv, 5, padding=2), nn.ReLU(), nn.Conv1d(conv, conv, 5, padding=2), nn.ReLU()
        )
        self.mlp = nn.Sequential(
            nn.Linear(FEATURES + 2 * conv + conv, hidden), nn.ReLU(),
            nn.Linear(hidden, hidden), nn.ReLU(),
            nn.Linear(hidden, len(THREAD_STATES)),
        )
        self.register_buffer("mean", torch.zeros(FEATURES))
        self.register_buffer("std", torch.ones(FEATURES))

    def forward(self, scalars: torch.Tensor, windows: torch.Tensor) -> torch.Tensor:
        """Return logits (batch, 5) for features (batch, F) and windows (batch, C, W)."""
        h = self.conv(windows)
        pooled = torch.cat([h.mean(dim=2), h.amax(dim=2), h[:, :, -1]], dim=1)
        x = (scalars - self.mean) / self.std
        return self.mlp(torch.cat([x, pooled], dim=1))  # type: ignore[no-any-return]


def batch(evidence: list[ThreadEvidence]) -> tuple[torch.Tensor, torch.Tensor]:
    """Return the features and windows of ``evidence`` as tensors."""
    scalars = torch.from_numpy(np.stack([features(e) for e in evidence]))
    windows = torch.from_numpy(np.stack([window(e) for e in evidence]))
    return scalars, windows


class ThreadNetJudge:
    """The trained model behind the ``ThreadJudge`` protocol (calibrated by its temperature)."""

    name = "thread-net"

    def __init__(self, model: ThreadNet, temperature: float, version: str) -> None:
        self.model = model.eval()
        self.temperature = temperature
        self.version = version

    def probabilities(self, evidence: ThreadEvidence) -> dict[ThreadState, float]:
        """Return the calibrated P(state | series so far)."""
        scalars = torch.from_numpy(features(evidence)).unsqueeze(0)
        windows = torch.from_numpy(window(evidence)).unsqueeze(0)
        with torch.inference_mode():
            p = torch.softmax(self.model(scalars, windows)[0] / self.temperature, dim=0).tolist()
        return {s: float(v) for s, v in zip(THREAD_STATES, p, strict=True)}


def load_thread_net(directory: Path = WEIGHTS_DIR) -> ThreadNetJudge:
    """Load the shipped weights and card (version, temperature) of the thread-state model."""
    pin_inference_threads()
    card = ModelCard.read(NAME, directory)
    model = ThreadNet()
    state = torch.load(directory / card.weights_file, map_location="cpu", weights_only=True)
    model.load_state_dict(state)
    return ThreadNetJudge(model, card.temperature, card.version)

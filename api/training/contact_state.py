"""``unfasten train contact-state``: simulator evidence → split → fit → temperature → test → weights, card.

The data are :mod:`api.training.contact_data` samples (labels from the simulator's truth); the
split keeps the insert and probe samples of one placement in the same part. The model
(:class:`predicates.contact.contact_net.ContactNet`) is fitted with Adam on class-balanced cross
entropy, with the F/T bias and noise of the window augmented again every epoch; the epoch with
the lowest validation loss is kept; the temperature is fitted on the validation split and the
card's metrics are measured on the test split, which neither fitting nor calibration saw. The
temperature is kept ≥ 1 (:data:`MIN_TEMPERATURE`): a validation split without errors would
otherwise drive it towards 0.
"""

from __future__ import annotations

import copy
import hashlib
import io
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn

from api.training.contact_data import NOMINAL, PLACEMENTS, ContactSample, Progress, cached
from domain.observation import ContactState
from predicates.calibration import expected_calibration_error, fit_temperature
from predicates.contact.contact_net import NAME, PROBE_FEATURES, ContactNet, batch
from predicates.contact.contact_rule import STATES
from predicates.model_card import WEIGHTS_DIR, DataRecipe, ModelCard

DEFAULT_SAMPLES = 1600
DEFAULT_SEED = 0
SPLIT = {"train": 0.6, "validation": 0.2, "test": 0.2}
EPOCHS = 400
BATCH = 128
LEARNING_RATE = 3e-3
#: fine-tuning a promoted version on a learning round's merged set (docs/learning.md): a tenth of
#: the rate for a quarter of the epochs, from its weights and its input normalisation
FINE_TUNE_RATE = 3e-4
FINE_TUNE_EPOCHS = 100
WEIGHT_DECAY = 1e-4
MIN_TEMPERATURE = 1.0
HIDDEN = 48
AUGMENT_BIAS = 0.5  # N, extra constant lateral bias per sample and epoch (window channels)
AUGMENT_NOISE = 0.3  # N, extra white noise on the window's lateral samples
VERSION = "1"


def labels_of(samples: Sequence[ContactSample]) -> torch.Tensor:
    """Return the class index of each sample's true state (order of ``STATES``)."""
    return torch.tensor([STATES.index(s.label) for s in samples], dtype=torch.long)


def split(samples: Sequence[ContactSample], seed: int) -> dict[str, list[ContactSample]]:
    """Split by placement into train / validation / test (:data:`SPLIT` shares, seeded)."""
    groups = sorted({s.group for s in samples})
    order = np.random.default_rng(seed).permutation(len(groups))
    cut1 = int(SPLIT["train"] * len(groups))
    cut2 = cut1 + int(SPLIT["validation"] * len(groups))
    names = ["train" if k < cut1 else "validation" if k < cut2 else "test" for k in range(len(groups))]
    part = {groups[i]: names[k] for k, i in enumerate(order)}
    out: dict[str, list[ContactSample]] = {name: [] for name in SPLIT}
    for s in samples:
        out[part[s.group]].append(s)
    return out


def _augmented(window: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
    n = window.shape[0]
    present = (window.abs().sum(dim=(1, 2)) > 0).float().view(n, 1, 1)
    bias = torch.randn(n, 2, 1, generator=gen) * AUGMENT_BIAS / 3.0
    noise = torch.randn(n, 2, window.shape[2], generator=gen) * AUGMENT_NOISE / 3.0
    out = window.clone()
    out[:, 1:, :] += (bias + noise) * present
    return out


def fit(train: Sequence[ContactSample], validation: Sequence[ContactSample], seed: int,
        progress: Progress, epochs: int = EPOCHS, parent: ContactNet | None = None) -> ContactNet:
    """Fit a ContactNet on ``train`` for ``epochs``; return the epoch with the lowest validation loss.

    ``parent``: fine-tune a copy of this trained model (its normalisation kept) at
    :data:`FINE_TUNE_RATE` instead of training a fresh one; its own validation loss is the one to
    beat, so the result is never worse than it on the validation split.
    """
    gen = torch.Generator().manual_seed(seed)
    probe, window = batch([s.evidence for s in train])
    labels = labels_of(train)
    if parent is None:
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(seed)  # parameter initialisation, inside a forked RNG: nothing global changes
            model = ContactNet(HIDDEN)
        model.mean.copy_(probe.mean(dim=0))
        model.std.copy_(probe.std(dim=0).clamp_min(1e-3))
        model.mean[PROBE_FEATURES - 1] = 0.0  # leave the window flag a flag
        model.std[PROBE_FEATURES - 1] = 1.0
    else:
        model = copy.deepcopy(parent)
    v_probe, v_window = batch([s.evidence for s in validation])
    v_labels = labels_of(validation)
    counts = torch.bincount(labels, minlength=len(STATES)).float().clamp_min(1.0)
    loss_fn = nn.CrossEntropyLoss(weight=counts.sum() / (len(STATES) * counts))
    rate = LEARNING_RATE if parent is None else FINE_TUNE_RATE
    optimiser = torch.optim.AdamW(model.parameters(), lr=rate, weight_decay=WEIGHT_DECAY)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, epochs)
    best, best_state = float("inf"), {k: v.clone() for k, v in model.state_dict().items()}
    if parent is not None:
        model.eval()
        with torch.no_grad():
            best = float(nn.functional.cross_entropy(model(v_probe, v_window), v_labels))
        progress(f"fine-tuning from the parent: its validation loss {best:.4f}")
    for epoch in range(epochs):
        model.train()
        order = torch.randperm(len(labels), generator=gen)
        for start in range(0, len(labels), BATCH):
            idx = order[start : start + BATCH]
            optimiser.zero_grad()
            loss = loss_fn(model(probe[idx], _augmented(window[idx], gen)), labels[idx])
            loss.backward()  # type: ignore[no-untyped-call]
            optimiser.step()
        schedule.step()
        model.eval()
        with torch.no_grad():
            v_loss = float(nn.functional.cross_entropy(model(v_probe, v_window), v_labels))
        if v_loss < best:
            best, best_state = v_loss, {k: v.clone() for k, v in model.state_dict().items()}
        if epoch % 50 == 0 or epoch == epochs - 1:
            progress(f"epoch {epoch}: train loss {float(loss.detach()):.4f}, validation loss {v_loss:.4f}")
    model.load_state_dict(best_state)
    return model.eval()


def logits_of(model: ContactNet, samples: Sequence[ContactSample]) -> torch.Tensor:
    """Return the model's uncalibrated logits on ``samples``."""
    probe, window = batch([s.evidence for s in samples])
    with torch.no_grad():
        return model(probe, window)  # type: ignore[no-any-return]


def metrics(probs: np.ndarray, truth: Sequence[ContactState]) -> tuple[dict[str, float], dict[str, float]]:
    """Return (accuracy, ECE, abstention rate) and the per-class recall of probabilities ``probs``."""
    predicted = probs.argmax(axis=1)
    index = np.asarray([STATES.index(t) for t in truth])
    correct = predicted == index
    confidence = probs.max(axis=1)
    scores = {
        "accuracy": float(correct.mean()) if len(correct) else 0.0,
        "ece": expected_calibration_error(confidence, correct),
        "abstention": float((confidence < 0.8).mean()) if len(correct) else 0.0,
        "samples": float(len(correct)),
    }
    recall = {s.value: float(correct[index == k].mean()) if (index == k).any() else float("nan")
              for k, s in enumerate(STATES)}
    return scores, recall


def train_contact_state(samples: int, seed: int, out_dir: Path | None, progress: Progress) -> ModelCard:
    """Generate ``samples`` labelled probes from ``seed``, fit, calibrate, test; write weights and card."""
    made = cached(samples, seed, NOMINAL, progress)
    parts = split(made.samples, seed)
    progress(" · ".join(f"{k} {len(v)}" for k, v in parts.items()))
    fitted = fit_calibrated(parts, seed, progress)
    scores, recall = metrics(fitted.test_probs, [s.label for s in parts["test"]])
    directory = out_dir or WEIGHTS_DIR
    directory.mkdir(parents=True, exist_ok=True)
    weights = weights_of(fitted.model)
    (directory / f"{NAME}.pt").write_bytes(weights)
    metrics_of_card = {
        **scores,
        "fitted_temperature": fitted.fitted_temperature,
        **({"generation_seconds": made.seconds} if made.seconds is not None else {}),
    }
    card = card_of(fitted, weights, len(made.samples), samples, seed, metrics_of_card, recall)
    temperature = fitted.temperature
    card.write(directory)
    progress(f"test: accuracy {scores['accuracy']:.4f}, ECE {scores['ece']:.4f}, T={temperature:.3f}")
    return card


def weights_of(model: ContactNet) -> bytes:
    """Return the model's state dict as the bytes of a ``.pt`` file."""
    buffer = io.BytesIO()
    torch.save(model.state_dict(), buffer)
    return buffer.getvalue()


@dataclass(frozen=True)
class Fitted:
    """A trained, calibrated model and what calibration and the test split said."""

    model: ContactNet
    temperature: float
    fitted_temperature: float
    seconds: float
    test_probs: NDArray[np.float64]


def fit_calibrated(parts: dict[str, list[ContactSample]], seed: int, progress: Progress,
                   epochs: int = EPOCHS, parent: ContactNet | None = None) -> Fitted:
    """Fit on the train split, temperature-scale on validation, and score the test split (one core)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # one core: the simulator and the other trainers keep the other
    try:
        start = time.perf_counter()
        model = fit(parts["train"], parts["validation"], seed, progress, epochs, parent)
        fitted_t = fit_temperature(logits_of(model, parts["validation"]), labels_of(parts["validation"]))
        # a validation split the model gets all right drives T towards 0 (ever sharper, never wrong
        # there): it cannot say how sharp to be, so calibration may soften the model but never sharpen it
        temperature = max(fitted_t, MIN_TEMPERATURE)
        seconds = time.perf_counter() - start
        probs = torch.softmax(logits_of(model, parts["test"]) / temperature, dim=1).numpy()
    finally:
        torch.set_num_threads(threads)
    return Fitted(model, temperature, fitted_t, seconds, np.asarray(probs, dtype=np.float64))


def card_of(
    fitted: Fitted,
    weights: bytes,
    made: int,
    samples: int,
    seed: int,
    scores: dict[str, float],
    recall: dict[str, float],
) -> ModelCard:
    """Return the model card of freshly trained weights."""
    return ModelCard(
        name=NAME,
        version=f"{VERSION}-{hashlib.sha256(weights).hexdigest()[:8]}",
        task="contact state of the nut-runner's sleeve on a screw head: success / part / lost",
        classes=[s.value for s in STATES],
        inputs="ContactEvidence: probe features (rim offset vs each state's expected offset, "
        "4 lateral rises, 4 guard stops, 4 sleeve-force changes, 2 turn-test angles, geometry, "
        "the geometric rule's log posterior) + force window fz/fx/fy (masked when empty)",
        architecture=f"Conv1d(3→8→8, k3) mean+max pooled, masked; "
        f"MLP ({PROBE_FEATURES}+16)→{HIDDEN}→{HIDDEN}→3; temperature-scaled",
        parameters=sum(p.numel() for p in fitted.model.parameters()),
        weights_file=f"{NAME}.pt",
        weights_bytes=len(weights),
        recipe=DataRecipe(
            generator="api.training.contact_data:generate",
            samples=made,
            seed=seed,
            randomisation={**NOMINAL.as_recipe(), "sizes": "M5–M20", "placements_per_screw": PLACEMENTS,
                           "augment_bias_n": AUGMENT_BIAS, "augment_noise_n": AUGMENT_NOISE},
            split=SPLIT,
        ),
        temperature=fitted.temperature,
        metrics=scores,
        per_class_recall=recall,
        training_seconds=round(fitted.seconds, 1),
        command=f"unfasten train contact-state --n {samples} --seed {seed}",
    )

"""``unfasten train thread-state``: sim turn-offs → prefixes → split → fit → temperature → test → weights.

The data are :mod:`api.training.thread_data` runs (one cooperated turn-off each, labels from the
simulator's truth after every control cycle). A run gives many samples, its prefixes
(:func:`prefix_samples`): a seeded choice of cycles per label, always including the first cycles
of a fault's onset and of the release (where an early verdict is earned) and the cycles just
before them. The split keeps the variants of one seated screw in the same part. The model
(:class:`predicates.thread.thread_net.ThreadNet`) is fitted with AdamW on class-balanced cross
entropy; the epoch with the lowest validation loss is kept; the temperature is fitted on the
validation split (never below 1, as for the contact-state model) and the card's metrics are
measured on the test split, which neither fitting nor calibration saw.
"""

from __future__ import annotations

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

from api.training.thread_data import NOMINAL, VARIANTS, Progress, ThreadRun, cached
from domain.evidence import ThreadEvidence
from domain.thread import THREAD_STATES, ThreadState
from predicates.calibration import expected_calibration_error, fit_temperature
from predicates.model_card import WEIGHTS_DIR, DataRecipe, ModelCard
from predicates.thread.thread_net import CHANNELS, FEATURES, NAME, WINDOW, ThreadNet, batch
from primitives.skills.unfasten import DECLARE_CONFIDENCE

DEFAULT_RUNS = 1200
DEFAULT_SEED = 0
SPLIT = {"train": 0.6, "validation": 0.2, "test": 0.2}
PER_LABEL = 10  # random cycles per label and run
ONSET = 6  # cycles from each label's onset always taken (and as many before it)
EPOCHS = 60
BATCH = 256
LEARNING_RATE = 3e-3
WEIGHT_DECAY = 1e-4
MIN_TEMPERATURE = 1.0
HIDDEN = 64
VERSION = "1"


@dataclass(frozen=True)
class ThreadSample:
    """One prefix of a run: the evidence so far and the true state then."""

    evidence: ThreadEvidence
    label: ThreadState
    group: int


def prefix_samples(run: ThreadRun, rng: np.random.Generator) -> list[ThreadSample]:
    """Return labelled prefixes of ``run``: per label a random choice plus the cycles around its onset."""
    labels = run.labels()
    chosen: set[int] = set()
    for state in set(labels) - {None}:
        ticks = [k for k, label in enumerate(labels) if label is state]
        chosen.update(int(k) for k in rng.choice(ticks, size=min(PER_LABEL, len(ticks)), replace=False))
        onset = ticks[0]
        chosen.update(range(max(0, onset - ONSET), onset + ONSET))
    out = []
    for k in sorted(chosen):
        label = labels[k] if k < len(labels) else None
        if label is not None:
            out.append(ThreadSample(run.evidence.prefix(k + 1), label, run.group))
    return out


def samples_of(runs: Sequence[ThreadRun], seed: int) -> list[ThreadSample]:
    """Return the prefix samples of every run (seeded)."""
    rng = np.random.default_rng(seed)
    return [s for run in runs for s in prefix_samples(run, rng)]


def split(runs: Sequence[ThreadRun], seed: int) -> dict[str, list[ThreadRun]]:
    """Split by seated screw into train / validation / test (:data:`SPLIT` shares, seeded)."""
    groups = sorted({r.group for r in runs})
    order = np.random.default_rng(seed).permutation(len(groups))
    cut1 = int(SPLIT["train"] * len(groups))
    cut2 = cut1 + int(SPLIT["validation"] * len(groups))
    names = ["train" if k < cut1 else "validation" if k < cut2 else "test" for k in range(len(groups))]
    part = {groups[i]: names[k] for k, i in enumerate(order)}
    out: dict[str, list[ThreadRun]] = {name: [] for name in SPLIT}
    for r in runs:
        out[part[r.group]].append(r)
    return out


def labels_of(samples: Sequence[ThreadSample]) -> torch.Tensor:
    """Return the class index of each sample's true state (order of ``THREAD_STATES``)."""
    return torch.tensor([THREAD_STATES.index(s.label) for s in samples], dtype=torch.long)


def fit(train: Sequence[ThreadSample], validation: Sequence[ThreadSample], seed: int,
        progress: Progress) -> ThreadNet:
    """Fit a ThreadNet on ``train``; return the epoch with the lowest validation loss."""
    gen = torch.Generator().manual_seed(seed)
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)  # parameter initialisation, inside a forked RNG: nothing global changes
        model = ThreadNet(HIDDEN)
    scalars, windows = batch([s.evidence for s in train])
    labels = labels_of(train)
    model.mean.copy_(scalars.mean(dim=0))
    model.std.copy_(scalars.std(dim=0).clamp_min(1e-3))
    v_scalars, v_windows = batch([s.evidence for s in validation])
    v_labels = labels_of(validation)
    counts = torch.bincount(labels, minlength=len(THREAD_STATES)).float().clamp_min(1.0)
    loss_fn = nn.CrossEntropyLoss(weight=counts.sum() / (len(THREAD_STATES) * counts))
    optimiser = torch.optim.AdamW(model.parameters(), lr=LEARNING_RATE, weight_decay=WEIGHT_DECAY)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, EPOCHS)
    best, best_state = float("inf"), {k: v.clone() for k, v in model.state_dict().items()}
    for epoch in range(EPOCHS):
        model.train()
        order = torch.randperm(len(labels), generator=gen)
        for start in range(0, len(labels), BATCH):
            idx = order[start : start + BATCH]
            optimiser.zero_grad()
            loss = loss_fn(model(scalars[idx], windows[idx]), labels[idx])
            loss.backward()  # type: ignore[no-untyped-call]
            optimiser.step()
        schedule.step()
        model.eval()
        with torch.no_grad():
            v_loss = float(nn.functional.cross_entropy(model(v_scalars, v_windows), v_labels))
        if v_loss < best:
            best, best_state = v_loss, {k: v.clone() for k, v in model.state_dict().items()}
        if epoch % 10 == 0 or epoch == EPOCHS - 1:
            progress(f"epoch {epoch}: train loss {float(loss.detach()):.4f}, validation loss {v_loss:.4f}")
    model.load_state_dict(best_state)
    return model.eval()


def logits_of(model: ThreadNet, samples: Sequence[ThreadSample]) -> torch.Tensor:
    """Return the model's uncalibrated logits on ``samples``."""
    scalars, windows = batch([s.evidence for s in samples])
    with torch.no_grad():
        return model(scalars, windows)  # type: ignore[no-any-return]


def metrics(
    probs: NDArray[np.float64], truth: Sequence[ThreadState]
) -> tuple[dict[str, float], dict[str, float]]:
    """Return (accuracy, ECE, abstention rate, samples) and the per-class recall of ``probs``."""
    predicted = probs.argmax(axis=1)
    index = np.asarray([THREAD_STATES.index(t) for t in truth])
    correct = predicted == index
    confidence = probs.max(axis=1)
    scores = {
        "accuracy": float(correct.mean()) if len(correct) else 0.0,
        "ece": expected_calibration_error(confidence, correct),
        "abstention": float((confidence < DECLARE_CONFIDENCE).mean()) if len(correct) else 0.0,
        "samples": float(len(correct)),
    }
    recall = {s.value: float(correct[index == k].mean()) if (index == k).any() else float("nan")
              for k, s in enumerate(THREAD_STATES)}
    return scores, recall


def train_thread_state(runs: int, seed: int, out_dir: Path | None, progress: Progress) -> ModelCard:
    """Generate ``runs`` labelled turn-offs from ``seed``, fit, calibrate, test; write weights and card."""
    made = cached(runs, seed, NOMINAL, progress)
    parts = {k: samples_of(v, seed + i) for i, (k, v) in enumerate(split(made.runs, seed).items())}
    progress(" · ".join(f"{k} {len(v)} prefixes" for k, v in parts.items()))
    fitted = _fit_calibrated(parts, seed, progress)
    scores, recall = metrics(fitted.test_probs, [s.label for s in parts["test"]])
    directory = out_dir or WEIGHTS_DIR
    directory.mkdir(parents=True, exist_ok=True)
    buffer = io.BytesIO()
    torch.save(fitted.model.state_dict(), buffer)
    weights = buffer.getvalue()
    (directory / f"{NAME}.pt").write_bytes(weights)
    card_metrics = {
        **scores,
        "fitted_temperature": fitted.fitted_temperature,
        "runs": float(len(made.runs)),
        **({"generation_seconds": made.seconds} if made.seconds is not None else {}),
    }
    card = _card(fitted, weights, len(made.runs), runs, seed, card_metrics, recall)
    card.write(directory)
    progress(f"test: accuracy {scores['accuracy']:.4f}, ECE {scores['ece']:.4f}, T={fitted.temperature:.3f}")
    return card


@dataclass(frozen=True)
class _Fitted:
    """A trained, calibrated model and what calibration and the test split said."""

    model: ThreadNet
    temperature: float
    fitted_temperature: float
    seconds: float
    test_probs: NDArray[np.float64]


def _fit_calibrated(parts: dict[str, list[ThreadSample]], seed: int, progress: Progress) -> _Fitted:
    """Fit on the train split, temperature-scale on validation, and score the test split (one core)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # one core: the simulator and the other trainers keep the other
    try:
        start = time.perf_counter()
        model = fit(parts["train"], parts["validation"], seed, progress)
        fitted_t = fit_temperature(logits_of(model, parts["validation"]), labels_of(parts["validation"]))
        temperature = max(fitted_t, MIN_TEMPERATURE)
        seconds = time.perf_counter() - start
        probs = torch.softmax(logits_of(model, parts["test"]) / temperature, dim=1).numpy()
    finally:
        torch.set_num_threads(threads)
    return _Fitted(model, temperature, fitted_t, seconds, np.asarray(probs, dtype=np.float64))


def _card(
    fitted: _Fitted, weights: bytes, made: int, runs: int, seed: int, scores: dict[str, float],
    recall: dict[str, float],
) -> ModelCard:
    """Return the model card of freshly trained weights."""
    return ModelCard(
        name=NAME,
        version=f"{VERSION}-{hashlib.sha256(weights).hexdigest()[:8]}",
        task="thread state during unfasten's cooperated motion: turning / seized / stripped / "
        "cross-threaded / free",
        classes=[s.value for s in THREAD_STATES],
        inputs=f"ThreadEvidence: {FEATURES} features of the series so far (time, turns, travel in "
        "pitches, turns without travel, running torque vs nominal, stall time at the limit, sleeve "
        f"force and unloading, size, pitch, limit) + the latest {WINDOW} cycles × {CHANNELS} channels "
        "(torque/limit, torque/nominal, speed, Δangle, Δtravel, sleeve force, mask)",
        architecture=f"Conv1d({CHANNELS}→16→16, k5) mean+max+last pooled; MLP ({FEATURES}+48)→{HIDDEN}→"
        f"{HIDDEN}→5; temperature-scaled",
        parameters=sum(p.numel() for p in fitted.model.parameters()),
        weights_file=f"{NAME}.pt",
        weights_bytes=len(weights),
        recipe=DataRecipe(
            generator="api.training.thread_data:generate",
            samples=made,
            seed=seed,
            randomisation={**NOMINAL.as_recipe(), "sizes": "M5–M20", "variants_per_screw": VARIANTS,
                           "prefixes": f"{PER_LABEL} per label and run + {ONSET} either side of each onset"},
            split=SPLIT,
        ),
        temperature=fitted.temperature,
        metrics=scores,
        per_class_recall=recall,
        training_seconds=round(fitted.seconds, 1),
        command=f"unfasten train thread-state --n {runs} --seed {seed}",
    )

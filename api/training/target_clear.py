"""``unfasten train target-clear``: simulator crops → split by world → fit → temperature → threshold → card.

The data are :mod:`api.training.clearance_scenes` samples (labels from the simulator's truth);
the split keeps every world in one part. The CNN is fitted with the eight flips and rotations
of the crop (an obstacle over the head is one whatever its bearing), the temperature on the
validation split, and then the abstention threshold of a "clear" answer: the lowest confidence
at which no obstructed validation head would be grounded clear, with a margin. Test metrics go
on the card; the weights and the card are the only files written.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from numpy.typing import NDArray

from api.training.clearance_scenes import (
    FASTENERS,
    PER_WORLD,
    PITCH,
    RANDOMISATION,
    SIZES,
    ClearanceSample,
    ClearanceScenes,
)
from api.training.trainer import Progress
from predicates.calibration import expected_calibration_error, fit_temperature
from predicates.clearance.clearance_net import (
    CLASSES,
    NAME,
    ClearanceNet,
    NeuralClearance,
    batch,
    weights_path,
)
from predicates.model_card import WEIGHTS_DIR, DataRecipe, ModelCard

VERSION = "2"
SPLIT = {"train": 0.7, "validation": 0.15, "test": 0.15}
EPOCHS = 40
BATCH = 64
THRESHOLD_MARGIN = 0.02  # above the most confident "clear" of an obstructed validation head
MIN_THRESHOLD, MAX_THRESHOLD = 0.8, 0.995


def split(samples: Sequence[ClearanceSample], seed: int) -> dict[str, list[ClearanceSample]]:
    """Split by world (PER_WORLD consecutive samples), shuffled by ``seed``."""
    groups = (len(samples) + PER_WORLD - 1) // PER_WORLD
    order = np.random.default_rng(seed + 1).permutation(groups)
    cut1 = int(SPLIT["train"] * groups)
    cut2 = cut1 + max(1, int(SPLIT["validation"] * groups))
    part = {
        int(g): "train" if k < cut1 else "validation" if k < cut2 else "test" for k, g in enumerate(order)
    }
    out: dict[str, list[ClearanceSample]] = {name: [] for name in SPLIT}
    for i, sample in enumerate(samples):
        out[part[i // PER_WORLD]].append(sample)
    return out


def labels_of(samples: Sequence[ClearanceSample]) -> torch.Tensor:
    """Return the class indices (0 clear, 1 obstructed)."""
    return torch.tensor([int(s.obstructed) for s in samples], dtype=torch.long)


def _augment(images: torch.Tensor, k: int) -> torch.Tensor:
    """Return one of the eight rotations and flips of the crops."""
    out = torch.rot90(images, k % 4, dims=(2, 3))
    return torch.flip(out, dims=(3,)) if k >= 4 else out


def fit(train: Sequence[ClearanceSample], seed: int, progress: Progress,
        epochs: int = EPOCHS) -> ClearanceNet:
    """Fit the CNN on ``train`` (Adam, cosine-decayed rate, class-balanced loss, flip/rotate)."""
    torch.manual_seed(seed)  # the model's initial weights; a local generator drives the batches
    gen = torch.Generator().manual_seed(seed)
    model = ClearanceNet()
    images, scalars = batch([s.evidence for s in train])
    labels = labels_of(train)
    share = float(labels.float().mean().clamp(0.05, 0.95))
    loss_fn = torch.nn.CrossEntropyLoss(weight=torch.tensor([0.5 / (1 - share), 0.5 / share]))
    optimiser = torch.optim.AdamW(model.parameters(), lr=3e-3, weight_decay=1e-4)
    steps = epochs * ((len(train) + BATCH - 1) // BATCH)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, max_lr=3e-3, total_steps=steps)
    model.train()
    for epoch in range(epochs):
        order = torch.randperm(len(train), generator=gen)
        total = 0.0
        for start in range(0, len(train), BATCH):
            idx = order[start : start + BATCH]
            k = int(torch.randint(0, 8, (1,), generator=gen))
            optimiser.zero_grad()
            loss = loss_fn(model(_augment(images[idx], k), scalars[idx]), labels[idx])
            loss.backward()  # type: ignore[no-untyped-call]
            optimiser.step()
            schedule.step()
            total += float(loss.detach()) * len(idx)
        if epoch % 10 == 9:
            progress(f"  epoch {epoch + 1}/{epochs}: loss {total / len(train):.4f}")
    return model.eval()


def logits_of(model: ClearanceNet, samples: Sequence[ClearanceSample]) -> torch.Tensor:
    """Return the uncalibrated logits of ``samples``."""
    images, scalars = batch([s.evidence for s in samples])
    with torch.no_grad():  # not inference mode: the temperature fit differentiates through these
        return torch.as_tensor(model(images, scalars))


def clear_threshold(p_clear: NDArray[np.float64], obstructed: NDArray[np.bool_]) -> float:
    """Return the confidence a "clear" answer needs so that no obstructed validation head passes."""
    worst = float(p_clear[obstructed].max()) if obstructed.any() else 0.0
    return float(np.clip(worst + THRESHOLD_MARGIN, MIN_THRESHOLD, MAX_THRESHOLD))


def metrics(
    p_clear: NDArray[np.float64], obstructed: Sequence[bool], threshold: float
) -> tuple[dict[str, float], dict[str, float]]:
    """Return the metrics and per-class recall of P(clear) against the truth.

    ``falsely_clear`` is the share of obstructed heads grounded clear with a confidence at or
    above ``threshold`` (what would send the tool in); ``abstention`` the share of answers below
    the threshold of their side (``threshold`` for clear, 0.8 for obstructed).
    """
    truth = np.asarray(obstructed, dtype=bool)
    p = np.asarray(p_clear, dtype=np.float64)
    said_clear = p >= 0.5
    confidence = np.where(said_clear, p, 1.0 - p)
    correct = said_clear != truth
    grounded_clear = p >= threshold
    abstained = np.where(said_clear, p < threshold, 1.0 - p < MIN_THRESHOLD)
    recall = {
        "clear": float(said_clear[~truth].mean()) if (~truth).any() else 1.0,
        "obstructed": float((~said_clear[truth]).mean()) if truth.any() else 1.0,
    }
    result = {
        "accuracy": float(correct.mean()),
        "ece": expected_calibration_error(confidence, correct),
        "falsely_clear": float(grounded_clear[truth].mean()) if truth.any() else 0.0,
        "falsely_clear_argmax": float(said_clear[truth].mean()) if truth.any() else 0.0,
        "abstention": float(abstained.mean()),
        "samples": float(len(p)),
        "obstructed_share": float(truth.mean()),
    }
    return result, recall


def ms_per_call(classifier: NeuralClearance, samples: Sequence[ClearanceSample], calls: int = 200) -> float:
    """Return the mean wall time of one single-item call (ms) on one thread."""
    items = [s.evidence for s in samples[:calls]]
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        classifier.clear_probability(items[0])
        start = time.perf_counter()
        for item in items:
            classifier.clear_probability(item)
        return (time.perf_counter() - start) / max(len(items), 1) * 1000
    finally:
        torch.set_num_threads(threads)


def train_target_clear(samples: int, seed: int, out_dir: Path | None, progress: Progress) -> ModelCard:
    """Generate ``samples`` crops from ``seed``; train, calibrate, pick the threshold; write weights, card."""
    directory = WEIGHTS_DIR if out_dir is None else out_dir
    directory.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    progress(f"target-clear: generating {samples} simulator crops (seed {seed})")
    data = ClearanceScenes(seed, "training").samples(samples, progress)
    generated = time.perf_counter() - start
    progress(f"  generated in {generated:.0f} s")
    fitted = fit_calibrated(split(data, seed), seed, progress)
    model, temperature, threshold, scores = fitted.model, fitted.temperature, fitted.threshold, fitted.scores
    scores.update(generation_seconds=generated)
    path = weights_path(directory)
    torch.save(model.state_dict(), path)
    card = card_of(model, path, samples, seed, temperature, scores, fitted.recall, fitted.seconds)
    card.write(directory)
    progress(
        f"  test: accuracy {scores['accuracy']:.4f}, falsely clear {scores['falsely_clear']:.4f}, "
        f"ECE {scores['ece']:.4f}, threshold {threshold:.3f}, wrote {path}"
    )
    return card


@dataclass(frozen=True)
class Fitted:
    """A fitted, calibrated model, its abstention threshold, and its test split's scores."""

    model: ClearanceNet
    temperature: float
    threshold: float
    scores: dict[str, float]
    recall: dict[str, float]
    seconds: float


def fit_calibrated(parts: dict[str, list[ClearanceSample]], seed: int, progress: Progress,
                   epochs: int = EPOCHS) -> Fitted:
    """Fit on train, temperature and threshold on validation, score test (one core)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # one core: the simulator and the other trainers keep the other
    try:
        fit_start = time.perf_counter()
        model = fit(parts["train"], seed, progress, epochs)
        temperature = fit_temperature(logits_of(model, parts["validation"]), labels_of(parts["validation"]))
        fitted = time.perf_counter() - fit_start
    finally:
        torch.set_num_threads(threads)
    probe = NeuralClearance(model, temperature, MIN_THRESHOLD, VERSION)
    val = probe.clear_probabilities([s.evidence for s in parts["validation"]])
    threshold = clear_threshold(val, np.array([s.obstructed for s in parts["validation"]]))
    classifier = NeuralClearance(model, temperature, threshold, VERSION)
    test = parts["test"]
    scores, recall = metrics(
        classifier.clear_probabilities([s.evidence for s in test]), [s.obstructed for s in test], threshold
    )
    scores.update(clear_threshold=threshold, ms_per_call=ms_per_call(classifier, test))
    return Fitted(model, temperature, threshold, scores, recall, fitted)


def card_of(
    model: ClearanceNet,
    path: Path,
    samples: int,
    seed: int,
    temperature: float,
    scores: dict[str, float],
    recall: dict[str, float],
    fitted: float,
) -> ModelCard:
    """Return the model card of weights written at ``path`` (recipe of the ``training`` condition)."""
    r = RANDOMISATION["training"]
    recipe = DataRecipe(
        generator="api.training.clearance_scenes:ClearanceScenes (condition 'training')",
        samples=samples,
        seed=seed,
        randomisation={
            "depth_noise_scale": list(r.depth_noise),
            "aim_std_m": r.aim_std,
            "camera_tilt_deg": r.tilt_deg,
            "standoff_m": list(r.standoff),
            "standoff": "the range, nearer for a small nut by as much as locate nears it",
            "heads": f"{FASTENERS} per world, {' '.join(SIZES)} (M5-M12 twice as often), 30% nuts, "
            f"{PITCH[0]}-{PITCH[1]} head diameters apart",
            "clutter_obstacles": r.clutter,
            "lighting": "gain 0.5-1.5, tint ±15%, gamma 0.7-1.4, offset ±0.08, pixel noise 0.02",
            "colours": "cover, heads, obstacles",
            "obstacles": "per world 4 cables (r 2-7 mm), 3 foam blocks (15-50 mm, 6-25 mm high); "
            "over / edge / near / none of the target, settled under gravity",
            "label": "rays down the footprint (r 15 mm, less a stud): ≥ 12% covered above head top + 3 mm",
        },
        split=SPLIT,
    )
    return ModelCard(
        name=NAME,
        version=VERSION,
        task="target-clear / obstructs: does something lie over the fastener head (clear / obstructed)",
        classes=list(CLASSES),
        inputs="ClearanceEvidence: 32×32 crop ±24 mm (height above found and expected head top, holes, grey, "
        "footprint mask) "
        "+ measured obstruction, head found, depth offset, stud radius",
        architecture="Conv2d(5→16→32→32, k3, maxpool) → MLP (512+4)→64→2; temperature-scaled",
        parameters=sum(p.numel() for p in model.parameters()),
        weights_file=path.name,
        weights_bytes=path.stat().st_size,
        recipe=recipe,
        temperature=temperature,
        metrics=scores,
        per_class_recall=recall,
        training_seconds=fitted,
        command=f"unfasten train target-clear --n {samples} --seed {seed}",
    )

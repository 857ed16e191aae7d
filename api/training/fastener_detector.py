"""``unfasten train fastener-detector``: simulator frames → split by world → fit → temperature → card.

The data are :mod:`api.training.detector_scenes` frames (labels from the simulator's truth);
the split keeps every world in one part. The centre-heatmap net is fitted with CenterNet's
losses ("Objects as Points", Zhou et al. 2019, eq. 1–3: the penalty-reduced focal loss on a
Gaussian-splatted heatmap, L1 on the centre offset, here L1 on the log box size) and the
frame's horizontal and vertical flips; heads mostly hidden or cut by the frame's edge are left
out of the loss. The temperature is fitted on the validation split's peaks (a peak is a true
head when it overlaps one at IoU ≥ 0.5), then AP50 / AP75, recall and false positives per frame
are measured on the test split. The weights and the card are the only files written.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from numpy.typing import NDArray

from api.training.detector_scenes import (
    GLIMPSE,
    PER_WORLD,
    RANDOMISATION,
    SIZES,
    VISIBLE,
    DetectorFrame,
    DetectorScenes,
    HeadTruth,
)
from api.training.trainer import Progress
from predicates.calibration import expected_calibration_error, fit_temperature
from predicates.detector.detection_metrics import (
    FrameTruth,
    ScoredBox,
    average_precision,
    inside_share,
    iou,
    recall_and_false_positives,
)
from predicates.detector.fastener_net import KINDS, NAME, STRIDE, FastenerNet, features, weights_path
from predicates.detector.neural_detector import NeuralDetector, decode, pixel_box
from predicates.model_card import WEIGHTS_DIR, DataRecipe, ModelCard

VERSION = "1"
SPLIT = {"train": 0.7, "validation": 0.15, "test": 0.15}
EPOCHS = 24
BATCH = 32
GRID = (60, 80)  # output cells of a 320×240 frame
FRAME_SIZE = (320, 240)
SHAPE = (FRAME_SIZE[1], FRAME_SIZE[0])  # rows, columns


@dataclass(frozen=True)
class Labelled:
    """One frame reduced to what training needs: the net's input and the true heads."""

    image: torch.Tensor  # (3, 120, 160) float16
    heads: tuple[HeadTruth, ...]
    expected_flats_px: float
    truth: FrameTruth  # every head, whatever its size
    sized: FrameTruth  # the heads of the target's size


def labelled(frame: DetectorFrame) -> Labelled:
    """Return the compact training item of a frame."""
    image = torch.from_numpy(features(frame.frame)).to(torch.float16)
    return Labelled(
        image, frame.heads, frame.expected_flats_px, frame.truth(), frame.truth(frame.expected_flats_px)
    )


def split(items: Sequence[Labelled], seed: int) -> dict[str, list[Labelled]]:
    """Split by world (PER_WORLD consecutive frames), shuffled by ``seed``."""
    groups = (len(items) + PER_WORLD - 1) // PER_WORLD
    order = np.random.default_rng(seed + 1).permutation(groups)
    cut1 = int(SPLIT["train"] * groups)
    cut2 = cut1 + max(1, int(SPLIT["validation"] * groups))
    part = {
        int(g): "train" if k < cut1 else "validation" if k < cut2 else "test" for k, g in enumerate(order)
    }
    out: dict[str, list[Labelled]] = {name: [] for name in SPLIT}
    for i, item in enumerate(items):
        out[part[i // PER_WORLD]].append(item)
    return out


# -- targets -----------------------------------------------------------------------------------------
def _flip(head: HeadTruth, horizontal: bool, vertical: bool) -> HeadTruth:
    """Return the head as seen in the flipped frame (pixel x ↔ 319 − x, y ↔ 239 − y)."""
    w, h = FRAME_SIZE[0] - 1, FRAME_SIZE[1] - 1
    x0, y0, x1, y1 = head.box
    u, v = head.centre_px
    if horizontal:
        x0, x1, u = w - x1, w - x0, w - u
    if vertical:
        y0, y1, v = h - y1, h - y0, h - v
    return HeadTruth((x0, y0, x1, y1), (u, v), head.flats_px, head.kind, head.size, head.visible)


def targets(heads: Sequence[HeadTruth]) -> dict[str, NDArray[np.float32]]:
    """Return one frame's heatmap, loss mask and, at the centre cells, offset and log-size targets."""
    rows, cols = GRID
    heat = np.zeros((len(KINDS), rows, cols), dtype=np.float32)
    mask = np.ones((rows, cols), dtype=np.float32)
    regress = np.zeros((4, rows, cols), dtype=np.float32)
    centre = np.zeros((rows, cols), dtype=np.float32)
    ys, xs = np.mgrid[0:rows, 0:cols].astype(np.float32)
    for head in heads:
        u, v = head.centre_px
        inside = 0 <= u < FRAME_SIZE[0] and 0 <= v < FRAME_SIZE[1]
        if head.visible < GLIMPSE:
            continue
        if head.visible < VISIBLE or not inside:  # neither a head to find nor background
            x0, y0, x1, y1 = (int(math.floor(c / STRIDE)) for c in head.box)
            mask[max(0, y0) : max(0, y1 + 1), max(0, x0) : max(0, x1 + 1)] = 0.0
            continue
        cu, cv = u / STRIDE, v / STRIDE
        sigma = max(0.5, head.flats_px / STRIDE / 6.0)
        blob = np.exp(-((xs - cu + 0.5) ** 2 + (ys - cv + 0.5) ** 2) / (2 * sigma**2))
        k = KINDS.index(head.kind)
        heat[k] = np.maximum(heat[k], blob)
        cx, cy = min(int(cu), cols - 1), min(int(cv), rows - 1)
        heat[k, cy, cx] = 1.0
        left, top, right, bottom = head.box
        regress[:, cy, cx] = (
            cu - cx,
            cv - cy,
            math.log(max(right - left, 1.0)),
            math.log(max(bottom - top, 1.0)),
        )
        centre[cy, cx] = 1.0
    return {"heat": heat, "mask": mask, "regress": regress, "centre": centre}


def _batch(items: Sequence[Labelled], flips: Sequence[tuple[bool, bool]]) -> tuple[torch.Tensor, ...]:
    images, made = [], []
    for item, (fh, fv) in zip(items, flips, strict=True):
        image = item.image.float()
        dims = [d for d, f in ((2, fh), (1, fv)) if f]
        images.append(torch.flip(image, dims=dims) if dims else image)
        made.append(targets([_flip(h, fh, fv) for h in item.heads]))
    stack = {k: torch.from_numpy(np.stack([m[k] for m in made])) for k in made[0]}
    return torch.stack(images), stack["heat"], stack["mask"], stack["regress"], stack["centre"]


def loss_of(
    maps: torch.Tensor, heat: torch.Tensor, mask: torch.Tensor, regress: torch.Tensor, centre: torch.Tensor
) -> torch.Tensor:
    """Return CenterNet's focal loss on the heatmaps plus the L1 losses at the centre cells."""
    logits = maps[:, : len(KINDS)]
    p = torch.sigmoid(logits).clamp(1e-4, 1 - 1e-4)
    positive = (heat == 1.0).float()
    weight = mask[:, None]
    pos = -((1 - p) ** 2) * torch.log(p) * positive
    neg = -((1 - heat) ** 4) * p**2 * torch.log(1 - p) * (1 - positive) * weight
    count = positive.sum().clamp(min=1.0)
    focal = (pos.sum() + neg.sum()) / count
    at = centre[:, None]
    l1 = (torch.abs(maps[:, len(KINDS) :] - regress) * at).sum(dim=(0, 2, 3)) / count
    return focal + l1.sum()


def fit(train: Sequence[Labelled], seed: int, progress: Progress, epochs: int = EPOCHS) -> FastenerNet:
    """Fit the net on ``train`` (AdamW, one-cycle rate, random flips)."""
    torch.manual_seed(seed)  # the model's initial weights; a local generator drives the batches
    gen = torch.Generator().manual_seed(seed)
    model = FastenerNet()
    optimiser = torch.optim.AdamW(model.parameters(), lr=4e-3, weight_decay=1e-4)
    steps = epochs * ((len(train) + BATCH - 1) // BATCH)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, max_lr=4e-3, total_steps=steps)
    model.train()
    for epoch in range(epochs):
        order = torch.randperm(len(train), generator=gen).tolist()
        total = 0.0
        for start in range(0, len(train), BATCH):
            idx = order[start : start + BATCH]
            flips = [
                (bool(a), bool(b)) for a, b in torch.randint(0, 2, (len(idx), 2), generator=gen).tolist()
            ]
            images, heat, mask, regress, centre = _batch([train[i] for i in idx], flips)
            optimiser.zero_grad()
            loss = loss_of(model(images), heat, mask, regress, centre)
            loss.backward()  # type: ignore[no-untyped-call]
            optimiser.step()
            schedule.step()
            total += float(loss.detach()) * len(idx)
        if epoch % 4 == 3 or epoch == epochs - 1:
            progress(f"  epoch {epoch + 1}/{epochs}: loss {total / len(train):.4f}")
    return model.eval()


# -- calibration and metrics -------------------------------------------------------------------------
def peak_logits(model: FastenerNet, items: Sequence[Labelled]) -> tuple[torch.Tensor, torch.Tensor]:
    """Return the raw peak logits on ``items`` and whether each peak is a true head (IoU ≥ 0.5)."""
    logits: list[float] = []
    labels: list[int] = []
    with torch.inference_mode():
        for item in items:
            found = decode(model(item.image.float()[None])[0], 1.0, 0.01)
            taken = [False] * len(item.truth.heads)
            for peak in found:
                det = peak.detection(SHAPE)
                box = pixel_box(det.box)
                overlaps = [0.0 if taken[k] else iou(box, h) for k, h in enumerate(item.truth.heads)]
                best = int(np.argmax(overlaps)) if overlaps else -1
                if best >= 0 and overlaps[best] >= 0.5:
                    taken[best] = True
                    hit = 1
                elif any(inside_share(box, g) >= 0.5 for g in item.truth.ignore):
                    continue
                else:
                    hit = 0
                logits.append(math.log(det.score / (1.0 - det.score)))
                labels.append(hit)
    z = torch.tensor(logits, dtype=torch.float32)
    return torch.stack([torch.zeros_like(z), z], dim=1), torch.tensor(labels, dtype=torch.long)


def evaluate(detector: NeuralDetector, items: Sequence[Labelled]) -> dict[str, float]:
    """Return AP50, AP75, recall and false positives per frame (score ≥ 0.5), all heads and sized."""
    every: list[list[ScoredBox]] = []
    sized: list[list[ScoredBox]] = []
    for item in items:
        peaks = detector.peaks(item.image.float())
        every.append([ScoredBox(pixel_box(p.detection(SHAPE).box), p.score) for p in peaks])
        kept = detector.select(peaks, item.expected_flats_px, SHAPE)
        sized.append([ScoredBox(pixel_box(d.box), d.score) for d in kept])
    truth = [i.truth for i in items]
    target = [i.sized for i in items]
    recall, fp = recall_and_false_positives(every, truth, 0.5, 0.5)
    recall_sized, fp_sized = recall_and_false_positives(sized, target, 0.5, 0.5)
    return {
        "ap50": average_precision(every, truth, 0.5),
        "ap75": average_precision(every, truth, 0.75),
        "recall": recall,
        "false_positives_per_frame": fp,
        "ap50_target_size": average_precision(sized, target, 0.5),
        "ap75_target_size": average_precision(sized, target, 0.75),
        "recall_target_size": recall_sized,
        "false_positives_per_frame_target_size": fp_sized,
        "frames": float(len(items)),
        "heads": float(sum(len(t.heads) for t in truth)),
    }


def calibration_error(detector: NeuralDetector, items: Sequence[Labelled], model: FastenerNet) -> float:
    """Return the ECE of the calibrated peak scores (is the peak a head?) on ``items``."""
    logits, labels = peak_logits(model, items)
    p = torch.sigmoid(logits[:, 1] / detector.temperature).double().numpy()
    truth = labels.numpy().astype(bool)
    said = p >= 0.5
    confidence = np.where(said, p, 1.0 - p)
    return expected_calibration_error(confidence, said == truth)


def ms_per_call(detector: NeuralDetector, frames: Sequence[DetectorFrame], calls: int = 100) -> float:
    """Return the mean wall time of one ``detect`` call on a full frame (ms) on one thread."""
    items = [frames[k % len(frames)] for k in range(calls)]
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        detector.detect(items[0].frame, items[0].expected_flats_px)
        start = time.perf_counter()
        for item in items:
            detector.detect(item.frame, item.expected_flats_px)
        return (time.perf_counter() - start) / max(len(items), 1) * 1000
    finally:
        torch.set_num_threads(threads)


def train_fastener_detector(samples: int, seed: int, out_dir: Path | None, progress: Progress) -> ModelCard:
    """Render ``samples`` frames from ``seed``; train, calibrate; write the weights and the card."""
    directory = WEIGHTS_DIR if out_dir is None else out_dir
    directory.mkdir(parents=True, exist_ok=True)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # one core: the simulator and the other trainers keep the other
    try:
        start = time.perf_counter()
        progress(f"fastener-detector: rendering {samples} simulator frames (seed {seed})")
        timing: list[DetectorFrame] = []
        items = []
        for frame in DetectorScenes(seed, "training").frames(samples, progress):
            items.append(labelled(frame))
            if len(timing) < 20:
                timing.append(frame)
        generated = time.perf_counter() - start
        progress(f"  rendered in {generated:.0f} s")
        parts = split(items, seed)
        fit_start = time.perf_counter()
        model = fit(parts["train"], seed, progress)
        temperature = fit_temperature(*peak_logits(model, parts["validation"]))
        fitted = time.perf_counter() - fit_start
    finally:
        torch.set_num_threads(threads)
    path = weights_path(directory)
    torch.save(model.state_dict(), path)
    detector = NeuralDetector(model, temperature, VERSION)
    scores = evaluate(detector, parts["test"])
    scores.update(
        ece=calibration_error(detector, parts["test"], model),
        ms_per_call=ms_per_call(detector, timing),
        generation_seconds=generated,
    )
    card = _card(model, path, samples, seed, temperature, scores, fitted)
    card.write(directory)
    progress(
        f"  test: AP50 {scores['ap50']:.4f}, AP75 {scores['ap75']:.4f}, recall {scores['recall']:.4f}, "
        f"FP/frame {scores['false_positives_per_frame']:.3f}, T {temperature:.3f}, wrote {path}"
    )
    return card


def _card(
    model: FastenerNet,
    path: Path,
    samples: int,
    seed: int,
    temperature: float,
    scores: dict[str, float],
    fitted: float,
) -> ModelCard:
    r = RANDOMISATION["training"]
    recipe = DataRecipe(
        generator="api.training.detector_scenes:DetectorScenes (condition 'training')",
        samples=samples,
        seed=seed,
        randomisation={
            "depth_noise_scale": list(r.depth_noise),
            "aim_std_m": r.aim_std,
            "aimed_up_to_3cm_off": r.wander,
            "camera_tilt_deg": r.tilt_deg,
            "standoff_m": list(r.standoff),
            "clutter_obstacles": r.clutter,
            "lighting": "gain 0.5-1.5, tint ±15%, gamma 0.7-1.4, offset ±0.08, pixel noise 0.02",
            "colours": "cover, heads (grey 0.25-0.95, tinted), cables and foam",
            "texture_and_dirt": "low-frequency ×(1±0.12) texture, 0-11 dirt spots, 0-5 scratches",
            "world": f"4×3 jittered grid (pitch 55-90 mm) of {SIZES[0]}-{SIZES[-1]} screws and nuts (35 %) "
            "on a top cover, "
            "2 on a vertical side cover; tilt ≤ 2.5°, travel 0-2 mm; 2 cables, 2 foam blocks",
            "label": "true head-top hexagon projected into the frame: box, centre, kind; the shown share "
            f"from the segmentation (≥ {VISIBLE:.0%} must be found, < {GLIMPSE:.0%} absent, else ignored)",
        },
        split=SPLIT,
    )
    return ModelCard(
        name=NAME,
        version=VERSION,
        task="locate / mate: fastener heads in the eye-in-hand RGB-D frame (centre, box, screw or nut)",
        classes=list(KINDS),
        inputs="320×240 RGB-D frame averaged 2×2: height above the median depth (cm), depth holes, grey "
        "normalised per frame",
        architecture="FCN: conv s2 ×2 to stride 4, conv s2 + dilated 2, 4 to stride 8, nearest-up skip, "
        "1×1 head: heatmap per kind, centre offset, log box size (CenterNet); temperature-scaled peaks",
        parameters=sum(p.numel() for p in model.parameters()),
        weights_file=path.name,
        weights_bytes=path.stat().st_size,
        recipe=recipe,
        temperature=temperature,
        metrics=scores,
        per_class_recall={},
        training_seconds=fitted,
        command=f"unfasten train fastener-detector --n {samples} --seed {seed}",
    )

"""Average precision of head detections against the simulator's true head boxes (VOC / COCO style).

A detection matches the unmatched true head of largest IoU at or above the threshold, in order
of score; a detection lying at least half inside a head marked *ignore* (mostly hidden, cut by
the frame's edge, or of another size than the one asked for) is neither a true nor a false
positive (COCO's rule for crowd regions). AP is the area
under the precision–recall curve with precision made monotone (all-point interpolation, the
PASCAL VOC 2010+ rule; AP50 and AP75 at IoU 0.5 and 0.75 as in COCO).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatBox = tuple[float, float, float, float]


@dataclass(frozen=True)
class FrameTruth:
    """The true heads of one frame: boxes that must be found, and boxes that may be found."""

    heads: tuple[FloatBox, ...]
    ignore: tuple[FloatBox, ...] = ()


@dataclass(frozen=True)
class ScoredBox:
    """One detection in continuous pixel coordinates, with its score."""

    box: FloatBox
    score: float


def iou(a: FloatBox, b: FloatBox) -> float:
    """Return the intersection over union of two boxes (x0, y0, x1, y1)."""
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    if w <= 0 or h <= 0:
        return 0.0
    inter = w * h
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


def inside_share(a: FloatBox, region: FloatBox) -> float:
    """Return the share of box ``a`` inside ``region`` (COCO's rule for regions that may be found)."""
    w = min(a[2], region[2]) - max(a[0], region[0])
    h = min(a[3], region[3]) - max(a[1], region[1])
    area = (a[2] - a[0]) * (a[3] - a[1])
    return w * h / area if w > 0 and h > 0 and area > 0 else 0.0


def _match(found: Sequence[ScoredBox], truth: FrameTruth, threshold: float) -> list[tuple[float, bool]]:
    """Return (score, true positive) of the frame's counted detections, ignore matches left out."""
    taken = [False] * len(truth.heads)
    out: list[tuple[float, bool]] = []
    for det in sorted(found, key=lambda d: -d.score):
        overlaps = [0.0 if taken[k] else iou(det.box, h) for k, h in enumerate(truth.heads)]
        best = int(np.argmax(overlaps)) if overlaps else -1
        if best >= 0 and overlaps[best] >= threshold:
            taken[best] = True
            out.append((det.score, True))
        elif any(inside_share(det.box, g) >= 0.5 for g in truth.ignore):
            continue
        else:
            out.append((det.score, False))
    return out


def average_precision(
    found: Sequence[Sequence[ScoredBox]], truth: Sequence[FrameTruth], threshold: float
) -> float:
    """Return the AP at IoU ``threshold`` of per-frame detections against per-frame truth."""
    total = sum(len(t.heads) for t in truth)
    if total == 0:
        return 1.0
    pairs = [p for f, t in zip(found, truth, strict=True) for p in _match(f, t, threshold)]
    if not pairs:
        return 0.0
    pairs.sort(key=lambda p: -p[0])
    hits = np.array([p[1] for p in pairs], dtype=np.float64)
    tp = np.cumsum(hits)
    precision = tp / np.arange(1, len(hits) + 1)
    recall = tp / total
    return _area(np.asarray(recall), np.asarray(precision))


def _area(recall: NDArray[np.float64], precision: NDArray[np.float64]) -> float:
    r = np.concatenate([[0.0], recall, [1.0]])
    p = np.concatenate([[0.0], precision, [0.0]])
    p = np.maximum.accumulate(p[::-1])[::-1]
    steps = np.nonzero(r[1:] != r[:-1])[0]
    return float(np.sum((r[steps + 1] - r[steps]) * p[steps + 1]))


def recall_and_false_positives(
    found: Sequence[Sequence[ScoredBox]], truth: Sequence[FrameTruth], threshold: float, min_score: float
) -> tuple[float, float]:
    """Return the recall and the false positives per frame of detections scoring at least ``min_score``."""
    total = sum(len(t.heads) for t in truth)
    kept = [[d for d in f if d.score >= min_score] for f in found]
    pairs = [p for f, t in zip(kept, truth, strict=True) for p in _match(f, t, threshold)]
    tp = sum(p[1] for p in pairs)
    fp = len(pairs) - tp
    return (tp / total if total else 1.0), fp / max(len(truth), 1)

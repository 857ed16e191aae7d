"""``bench predicates --model fastener-detector``: the learned and the classical detector on fresh frames.

Two conditions, each rendered with a seed the training never used: ``nominal`` (the scenario's
depth noise and colours, default lighting, no clutter, small camera jitter, aimed at a head as
locate aims) and ``randomised`` (×3 depth noise, clutter, random lighting, colours, texture,
dirt and scratches, larger jitter, a fifth of the frames aimed up to 3 cm off). Both detectors
get the frame and the target's expected width across flats, as locate calls them; the truth is
every head of that size (±45 %) showing at least 60 % of its top in the frame. Rows per
detector: AP50, AP75 (COCO's IoU thresholds; the neurosymbolic paper's YOLOv5 reached
97.78 % AP75), recall and false positives per frame at a score of 0.5, and milliseconds per call;
for the learned detector also how often its screw / nut label and the ISO size class read off its
box at the head's depth are right.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from api.bench.bench_row import BenchRow
from api.bench.report import Progress
from api.training.detector_scenes import VISIBLE, DetectorFrame, DetectorScenes
from domain.detection import ScrewDetector
from predicates.detector.detection_metrics import (
    FrameTruth,
    ScoredBox,
    average_precision,
    iou,
    recall_and_false_positives,
)
from predicates.detector.neural_detector import NeuralDetector, pixel_box, size_class
from primitives.perception.detector import ClassicalDetector

CONDITIONS: dict[str, int] = {"nominal": 0, "randomised": 1}  # condition → seed shift
MIN_SCORE = 0.5  # score at which recall and false positives are counted


@dataclass
class Tally:
    """What one detector produced over a condition's frames; kind and size of its found heads."""

    found: list[list[ScoredBox]] = field(default_factory=list)
    seconds: float = 0.0
    kinds: list[bool] = field(default_factory=list)  # per found head: screw / nut right
    sizes: list[bool] = field(default_factory=list)  # per found head: ISO size class right


def _run(detector: ScrewDetector, tally: Tally, labelled: DetectorFrame) -> None:
    start = time.perf_counter()
    detections = detector.detect(labelled.frame, labelled.expected_flats_px)
    tally.seconds += time.perf_counter() - start
    tally.found.append([ScoredBox(pixel_box(d.box), d.score) for d in detections])
    if not isinstance(detector, NeuralDetector):
        return
    for d in detections:
        if d.score < MIN_SCORE:
            continue
        head = max(labelled.heads, key=lambda h: iou(pixel_box(d.box), h.box))
        if head.visible >= VISIBLE and iou(pixel_box(d.box), head.box) >= 0.5:
            tally.kinds.append(d.label == head.kind)
            tally.sizes.append(size_class(labelled.frame, d) == head.size)


def _rows(condition: str, name: str, tally: Tally, truth: list[FrameTruth]) -> tuple[list[BenchRow], float]:
    neural = name == "neural"
    case = f"{condition} · {name}"
    heads, frames = sum(len(t.heads) for t in truth), len(truth)
    ap50 = average_precision(tally.found, truth, 0.5)
    ap75 = average_precision(tally.found, truth, 0.75)
    recall, fp = recall_and_false_positives(tally.found, truth, 0.5, MIN_SCORE)
    ms = tally.seconds / max(frames, 1) * 1000
    rows = [
        BenchRow("detector AP50", case, ap50 * 100, "%", detail=f"{heads} heads in {frames} frames"),
        BenchRow(
            "detector AP75", case, ap75 * 100, "%", 99.0 if neural else None, True, "paper's YOLOv5: 97.78 %"
        ),
        BenchRow("detector recall", case, recall * 100, "%", detail=f"IoU ≥ 0.5, score ≥ {MIN_SCORE}"),
        BenchRow(
            "false positives", case, fp, "per frame", detail=f"IoU < 0.5 with any head, score ≥ {MIN_SCORE}"
        ),
        BenchRow(
            "detector inference",
            case,
            ms,
            "ms",
            3.0 if neural else None,
            detail="per 320×240 frame, one thread",
        ),
    ]
    if tally.kinds:
        rows += [
            BenchRow(
                "kind accuracy",
                case,
                _share(tally.kinds) * 100,
                "%",
                detail=f"screw / nut of {len(tally.kinds)} found heads",
            ),
            BenchRow(
                "size class accuracy",
                case,
                _share(tally.sizes) * 100,
                "%",
                detail="ISO M5–M20 from the box at its depth",
            ),
        ]
    return rows, ap75


def _share(flags: list[bool]) -> float:
    return sum(flags) / len(flags) if flags else 0.0


def fastener_detector_rows(n: int, seed: int, progress: Progress) -> list[BenchRow]:
    """Return the rows of every condition and detector on ``n`` fresh frames per condition."""
    import torch

    from predicates.detector.neural_detector import load_fastener_detector

    detectors: dict[str, ScrewDetector] = {
        "neural": load_fastener_detector(),
        "classical": ClassicalDetector(),
    }
    rows: list[BenchRow] = []
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        for condition, shift in CONDITIONS.items():
            progress(f"  {condition}: rendering {n} frames (seed {seed + shift})")
            tallies = {name: Tally() for name in detectors}
            truth: list[FrameTruth] = []
            for labelled in DetectorScenes(seed + shift, condition).frames(n, progress):
                truth.append(labelled.truth(labelled.expected_flats_px))
                for name, detector in detectors.items():
                    _run(detector, tallies[name], labelled)
            ap75: dict[str, float] = {}
            for name in detectors:
                made, ap75[name] = _rows(condition, name, tallies[name], truth)
                rows.extend(made)
            target = 0.0 if condition == "randomised" else None
            gain = (ap75["neural"] - ap75["classical"]) * 100
            rows.append(
                BenchRow("neural − classical", condition, gain, "points", target, True, "detector AP75")
            )
    finally:
        torch.set_num_threads(threads)
    return rows

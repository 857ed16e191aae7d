"""``bench predicates --model target-clear``: the target-clear groundings on fresh held-out crops.

Two conditions, each generated with a seed the training never used: ``nominal`` (the scenario's
depth noise, default colours and lighting, no clutter, small camera jitter) and ``randomised``
(×3 depth noise, clutter around the target, random lighting and colours, larger jitter). Rows per
grounding, the neural model (``target-clear``) and the obstruction threshold rule
(``clearance-rule``): accuracy, recall per class, the falsely-clear rate (obstructed heads
grounded clear at or above the grounding's threshold: the error that sends the tool into a
cable), ECE, abstention and inference time per call.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from api.bench.bench_row import BenchRow
from api.bench.report import Progress
from api.training.clearance_scenes import ClearanceSample, ClearanceScenes
from api.training.target_clear import metrics
from predicates.clearance.clearance_classifier import ClearanceClassifier
from predicates.clearance.clearance_rule import ClearanceRule

CONDITIONS: dict[str, int] = {"nominal": 0, "randomised": 1}  # condition → seed shift
BAND = (0.06, 0.18)  # true covered fraction around the 12 % label boundary, where labels are near-ties


def _timed(
    classifier: ClearanceClassifier, samples: Sequence[ClearanceSample]
) -> tuple[NDArray[np.float64], float]:
    """Return P(clear) of every sample and the mean milliseconds per call on one thread."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        start = time.perf_counter()
        p = np.array([classifier.clear_probability(s.evidence) for s in samples], dtype=np.float64)
        return p, (time.perf_counter() - start) / max(len(samples), 1) * 1000
    finally:
        torch.set_num_threads(threads)


def _rows(
    condition: str, grounding: str, classifier: ClearanceClassifier, samples: Sequence[ClearanceSample]
) -> tuple[list[BenchRow], float]:
    p, ms = _timed(classifier, samples)
    threshold = classifier.clear_threshold
    scores, recall = metrics(p, [s.obstructed for s in samples], threshold)
    neural = grounding == "neural"
    case = f"{condition} · {grounding}"
    n, blocked = len(samples), sum(s.obstructed for s in samples)
    falsely = round(scores["falsely_clear"] * blocked)
    covered = np.array([s.covered for s in samples])
    away = (covered < BAND[0]) | (covered > BAND[1])
    right = (p >= 0.5) != np.array([s.obstructed for s in samples])
    rows = [
        BenchRow(
            "target-clear accuracy",
            case,
            scores["accuracy"] * 100,
            "%",
            99.5 if neural else None,
            True,
            f"{round(scores['accuracy'] * n)}/{n} right (argmax)",
        ),
        BenchRow(
            "accuracy off the boundary",
            case,
            float(right[away].mean()) * 100,
            "%",
            detail=f"{int(away.sum())}/{n} crops covered < 6 % or > 18 %",
        ),
        *(BenchRow(f"recall {name}", case, value * 100, "%") for name, value in recall.items()),
        BenchRow(
            "falsely clear",
            case,
            scores["falsely_clear"] * 100,
            "%",
            0.1 if neural else None,
            detail=f"{falsely}/{blocked} obstructed heads grounded clear (p ≥ {threshold:.3f})",
        ),
        BenchRow("ECE", case, scores["ece"] * 100, "%", detail="15 bins"),
        BenchRow(
            "abstention",
            case,
            scores["abstention"] * 100,
            "%",
            detail=f"clear below {threshold:.3f}, obstructed below 0.8",
        ),
        BenchRow("inference", case, ms, "ms", 3.0 if neural else None, detail="per call, one thread"),
    ]
    return rows, scores["accuracy"]


def target_clear_rows(n: int, seed: int, progress: Progress) -> list[BenchRow]:
    """Return the rows of every condition and grounding on ``n`` fresh crops per condition."""
    from predicates.clearance.clearance_net import load_clearance_net

    groundings: dict[str, ClearanceClassifier] = {
        "neural": load_clearance_net(),
        "geometric": ClearanceRule(),
    }
    rows: list[BenchRow] = []
    for condition, shift in CONDITIONS.items():
        progress(f"  {condition}: generating {n} crops (seed {seed + shift})")
        samples = ClearanceScenes(seed + shift, condition).samples(n, progress)
        accuracy: dict[str, float] = {}
        for name, classifier in groundings.items():
            made, accuracy[name] = _rows(condition, name, classifier, samples)
            rows.extend(made)
        gain = (accuracy["neural"] - accuracy["geometric"]) * 100
        target = 0.0 if condition == "randomised" else None
        rows.append(
            BenchRow("neural − geometric", condition, gain, "points", target, True, "target-clear accuracy")
        )
    return rows

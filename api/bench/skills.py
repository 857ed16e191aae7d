"""The skill benches, the papers' experiments reproduced in simulation, as rows.

* locate — Table I of the neurosymbolic paper: random screws, four pipeline configurations, with the
  detector of each grounding mode (``geometric``: the classical depth-step detector; ``neural``: the
  learned fastener detector) side by side.
* insert — §IV.C: insertions from an estimate 2.5–9.5 mm off; re-inserts and the probe's confusion matrix.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

import numpy as np

from api.bench.bench_row import BenchRow
from api.bench.report import BenchReport
from api.bench.skill_trials import LOCATE_CONFIGS, InsertTrial, LocateTrial, insert_trials, locate_trials
from domain.observation import ContactState
from predicates.grounding import DEFAULT_MODE, contact_classifier, turn_check

STATES = (ContactState.SUCCESS, ContactState.PART, ContactState.LOST)
OFFSETS = "2.5–9.5 mm off"


MAX_PLANAR_MM = 0.5  # mm: the worst aim a located head may give the socket, over both covers


def _mean(values: Sequence[float]) -> float:
    return float(np.mean(values)) if len(values) else 0.0


def run_locate_bench(n: int = 120, seed: int = 0, groundings: Sequence[str] = ("geometric",)) -> BenchReport:
    """Table I: mean absolute pose error per pipeline configuration, and the insertion that follows.

    Each of ``groundings`` runs with its mode's detector on the same screws; with more than one,
    every case names the mode (``detector only · neural``).
    """
    from api.run_program import skill_models

    detectors = {mode: skill_models(mode).detector for mode in groundings}
    trials = locate_trials(n, seed, detectors)
    rows: list[BenchRow] = []
    for mode in groundings:
        for name in LOCATE_CONFIGS:
            case = name if len(groundings) == 1 else f"{name} · {mode}"
            rows += _locate_rows(case, [t for t in trials if t.config == name and t.detector == mode])
    title = (
        f"bench locate · {n} random screws · seed {seed} · detector of {', '.join(groundings)} "
        "(paper Table I: full pipeline 0.38 / 0.37 / 0.55 mm, 0.017 rad, 100%; "
        "detector only: YOLOv5 12.1%)"
    )
    return BenchReport("locate", title, tuple(rows), seed=seed, trials=n)


def _locate_rows(name: str, trials: list[LocateTrial]) -> list[BenchRow]:
    err = np.array([t.error_mm for t in trials]) if trials else np.zeros((0, 3))
    inserted = sum(t.inserted for t in trials)
    frame = "mean |error| in the true fastener frame"
    return [
        BenchRow("insert success", name, _mean([t.inserted for t in trials]) * 100, "%",
                 detail=f"{inserted}/{len(trials)} clamped after locating"),
        BenchRow("x error", name, _mean(np.abs(err[:, 0])), "mm", detail=frame),
        BenchRow("y error", name, _mean(np.abs(err[:, 1])), "mm", detail=frame),
        BenchRow("z error", name, _mean(np.abs(err[:, 2])), "mm", detail=f"{frame}, along the axis"),
        BenchRow("planar error", name, _mean(np.hypot(err[:, 0], err[:, 1])), "mm", detail="mean in-plane"),
        BenchRow("max planar error", name, float(np.hypot(err[:, 0], err[:, 1]).max()) if len(err) else 0.0,
                 "mm", MAX_PLANAR_MM,
                 detail="largest in-plane, both covers (vision paper: max 0.856 mm against its 0.88 mm gap)"),
        BenchRow("orientation error", name, _mean([t.normal_error for t in trials]), "rad",
                 detail="mean angle between the normals"),
        BenchRow("yaw error", name, _mean([t.yaw_error for t in trials]), "rad", detail="mean, mod 60°"),
        BenchRow("views", name, _mean([t.views for t in trials]), "views", detail="mean per locate"),
        BenchRow("wall time", name, _mean([t.wall for t in trials]), "s", detail="mean per locate"),
        BenchRow("found", name, sum(t.found for t in trials), "screws", detail=f"of {len(trials)}"),
    ]


def run_insert_bench(n: int = 200, seed: int = 0, grounding: str = DEFAULT_MODE) -> BenchReport:
    """§IV.C: insertions from 2.5–9.5 mm off; success, re-inserts, and the probe's confusion matrix.

    ``grounding`` chooses who decides each contact state: the geometric rule or the neural model,
    cross-checked with the probe's turn test unless the mode is a ``-solo`` one.
    """
    trials = insert_trials(n, seed, contact_classifier(grounding), turn_check(grounding))
    title = (
        f"bench insert · {n} insertions 2.5–9.5 mm off · seed {seed} · {grounding} contact grounding "
        "(paper: 40/40 success, probe accuracy 112/144 = 77.8%)"
    )
    return BenchReport("insert", title, tuple(_insert_rows(trials)), seed=seed, trials=n)


def confusion(trials: list[InsertTrial]) -> dict[ContactState, dict[ContactState, int]]:
    """Count the probe's decisions by ground truth (outer) and prediction (inner)."""
    counts = {a: dict.fromkeys(STATES, 0) for a in STATES}
    for t in trials:
        for actual, predicted in t.decisions:
            counts[actual][predicted] += 1
    return counts


def _insert_rows(trials: list[InsertTrial]) -> list[BenchRow]:
    matrix = confusion(trials)
    correct = sum(matrix[s][s] for s in STATES)
    total = sum(sum(row.values()) for row in matrix.values())
    reinserts = [t.reinserts for t in trials]
    rows = [
        BenchRow("succeeded", OFFSETS, sum(t.succeeded for t in trials), "insertions",
                 detail=f"of {len(trials)}"),
        BenchRow("median re-inserts", OFFSETS, float(np.median(reinserts)) if trials else 0.0, "re-inserts"),
        BenchRow("median actions", OFFSETS, float(np.median([t.actions for t in trials])) if trials else 0.0,
                 "actions"),
        BenchRow("probe accuracy", OFFSETS, correct / total * 100 if total else 0.0, "%",
                 detail=f"{correct}/{total} decisions right"),
        BenchRow("sim time per trial", OFFSETS, _mean([t.sim_seconds for t in trials]), "s"),
        BenchRow("wall time per trial", OFFSETS, _mean([t.wall for t in trials]), "s"),
    ]
    for t in trials:
        if not t.succeeded:  # named, so that the same seed can be traced (docs/robot-backend.md)
            rows.append(BenchRow("failed trial", f"trial {t.trial}", t.actions, "actions",
                                 detail=f"{t.fastener} {t.offset_mm:.1f} mm off: {t.path_text()}"))
    for k, count in sorted(Counter(reinserts).items()):
        rows.append(BenchRow("re-insert histogram", f"{k} re-inserts", count, "insertions"))
    for actual in STATES:
        for predicted in STATES:
            rows.append(BenchRow("probe decisions", f"{actual.value} → {predicted.value}",
                                 matrix[actual][predicted], "decisions", detail="ground truth → predicted"))
    return rows

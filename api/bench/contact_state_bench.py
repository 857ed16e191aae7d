"""``bench predicates --model contact-state``: the contact-state groundings on fresh held-out probes.

Two conditions, each generated with a seed the training never used: ``nominal`` (the training
recipe's ranges) and ``randomised`` (:data:`~api.training.contact_data.HARDER`: about three times
the F/T noise, a larger bias, a worse-calibrated sleeve). Rows per grounding: the neural model
(``contact-net``), the geometric rule (``contact-rule``) and the paper's eq. 7 criterion on the
force window (insert samples only; it never says lost, and its "init" counts as wrong).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np

from api.bench.bench_row import BenchRow
from api.bench.report import Progress
from api.training.contact_data import HARDER, NOMINAL, ContactSample, Randomisation, cached
from api.training.contact_state import metrics
from domain.evidence import ContactEvidence
from domain.observation import ContactState
from predicates.contact.contact_classifier import ContactClassifier
from predicates.contact.contact_rule import STATES, ContactRule
from primitives.contact.contact_model import (
    ContactThresholds,
    after_insert,
    clamp_coefficient,
    contact_coefficient,
)

CONDITIONS: dict[str, tuple[Randomisation, int]] = {"nominal": (NOMINAL, 0), "randomised": (HARDER, 1)}
THRESHOLD = 0.8  # the contact predicates' confidence threshold
CONTACT_FORCE = 10.0  # N, F*_z the skills hold the window at
Decide = Callable[[ContactEvidence], dict[ContactState, float]]


PAPER = ContactThresholds()


def eq7(evidence: ContactEvidence) -> dict[ContactState, float]:
    """Return the eq. 7 decision on the window as certain probabilities ("init" gives none)."""
    th = PAPER
    n = len(evidence.window_fz)
    c_c = contact_coefficient(evidence.window_fz, CONTACT_FORCE, th.sigma_z)
    c_s = clamp_coefficient(evidence.window_fx, evidence.window_fy, th.sigma_x, th.sigma_y)
    state = after_insert(c_c, c_s, th, n)
    return {s: (1.0 if s is state else 0.0) for s in STATES}


def _rows(condition: str, grounding: str, decide: Decide, samples: Sequence[ContactSample],
          neural: bool) -> tuple[list[BenchRow], float]:
    torch_threads = _single_thread()
    start = time.perf_counter()
    probs = np.asarray([[p[s] for s in STATES] for p in (decide(x.evidence) for x in samples)])
    ms = (time.perf_counter() - start) / max(len(samples), 1) * 1000
    _restore_threads(torch_threads)
    scores, recall = metrics(probs.reshape(-1, len(STATES)), [x.label for x in samples])
    case = f"{condition} · {grounding}"
    n = len(samples)
    rows = [
        BenchRow("contact accuracy", case, scores["accuracy"] * 100, "%", 99.5 if neural else None, True,
                 f"{round(scores['accuracy'] * n)}/{n} right"),
        *(BenchRow(f"recall {state}", case, value * 100, "%") for state, value in recall.items()),
        BenchRow("ECE", case, scores["ece"] * 100, "%", 2.0 if neural else None, detail="15 bins"),
        BenchRow("abstention", case, scores["abstention"] * 100, "%", detail=f"top confidence < {THRESHOLD}"),
        BenchRow("inference", case, ms, "ms", 3.0 if neural else None, detail="per call, one thread"),
    ]
    return rows, scores["accuracy"]


def _single_thread() -> int:
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    return threads


def _restore_threads(threads: int) -> None:
    import torch

    torch.set_num_threads(threads)


def contact_state_rows(n: int, seed: int, progress: Progress) -> list[BenchRow]:
    """Return the rows of every condition and grounding on ``n`` fresh samples per condition."""
    from predicates.contact.contact_net import load_contact_net

    groundings: dict[str, ContactClassifier] = {"neural": load_contact_net(), "geometric": ContactRule()}
    rows: list[BenchRow] = []
    for condition, (randomisation, shift) in CONDITIONS.items():
        samples = cached(n, seed + shift, randomisation, progress).samples
        accuracy: dict[str, float] = {}
        for name, classifier in groundings.items():
            made, accuracy[name] = _rows(condition, name, classifier.probabilities, samples, name == "neural")
            rows.extend(made)
        windowed = [s for s in samples if s.evidence.window_fz]
        made, _ = _rows(condition, "paper eq. 7", eq7, windowed, False)
        rows.extend(made)
        gain = (accuracy["neural"] - accuracy["geometric"]) * 100
        target = 0.0 if condition == "randomised" else None
        rows.append(BenchRow("neural − geometric", condition, gain, "points", target, True, "accuracy"))
    return rows

"""``bench predicates --model thread-state``: the thread judges on fresh held-out turn-offs.

Two conditions, each generated with a seed the training never used: ``nominal`` (the training
recipe's ranges) and ``randomised`` (:data:`~api.training.thread_data.HARDER`: wider thread
friction and breakaway, about three times the torque noise, larger torque and sleeve-force bias,
a worse-calibrated sleeve). ``n`` held-out samples make ``n // 4`` runs per condition (a run
gives about 25 labelled prefixes). Rows per judge (``neural``: the thread net, ``rule``: today's
rules, :class:`~primitives.skills.thread_rule.ThreadRule`) on the prefixes: accuracy, per-class
recall, ECE, abstention (top probability below the skill's declare confidence) and inference ms
per call. Then, replaying every cycle of each seized and stripped run as the skill would, the
spindle time at which each judge first declares the fault (mean over the runs where both did),
the neural/rule ratio, and the share of runs whose first confident verdict was wrong.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np
import torch

from api.bench.bench_row import BenchRow
from api.bench.report import Progress
from api.training.thread_data import HARDER, NOMINAL, Randomisation, ThreadRun, cached
from api.training.thread_state import ThreadSample, metrics, samples_of
from domain.evidence import ThreadEvidence
from domain.thread import THREAD_STATES, ThreadJudge, ThreadState
from predicates.thread.thread_net import ThreadNetJudge, batch, load_thread_net
from primitives.skills.thread_rule import ThreadRule
from primitives.skills.unfasten import DECLARE_CONFIDENCE
from sim.scenario import FaultKind

CONDITIONS: dict[str, tuple[Randomisation, int]] = {"nominal": (NOMINAL, 0), "randomised": (HARDER, 1)}
SAMPLES_PER_RUN = 4  # held-out samples asked for per run generated
EARLIER = 0.7  # target: the neural judge declares seized / stripped in ≤ 70% of the rule's spindle time
FAULT_TARGET = 99.0  # % recall on seized, stripped, cross-threaded


def _probabilities(judge: ThreadJudge, evidence: Sequence[ThreadEvidence]) -> np.ndarray:
    return np.asarray([[p[s] for s in THREAD_STATES] for p in (judge.probabilities(e) for e in evidence)])


def _accuracy_rows(condition: str, name: str, judge: ThreadJudge, samples: Sequence[ThreadSample],
                   neural: bool) -> tuple[list[BenchRow], float]:
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        start = time.perf_counter()
        probs = _probabilities(judge, [s.evidence for s in samples])
        ms = (time.perf_counter() - start) / max(len(samples), 1) * 1000
    finally:
        torch.set_num_threads(threads)
    scores, recall = metrics(probs.reshape(-1, len(THREAD_STATES)), [s.label for s in samples])
    case = f"{condition} · {name}"
    n = len(samples)
    faults = (ThreadState.SEIZED, ThreadState.STRIPPED, ThreadState.CROSS_THREADED)
    rows = [
        BenchRow("thread accuracy", case, scores["accuracy"] * 100, "%", None, True,
                 f"{round(scores['accuracy'] * n)}/{n} prefixes right"),
        *(BenchRow(f"recall {state}", case, value * 100, "%",
                   FAULT_TARGET if neural and ThreadState(state) in faults else None, True)
          for state, value in recall.items()),
        BenchRow("ECE", case, scores["ece"] * 100, "%", detail="15 bins"),
        BenchRow("abstention", case, scores["abstention"] * 100, "%",
                 detail=f"top probability < {DECLARE_CONFIDENCE}"),
        BenchRow("inference", case, ms, "ms", 3.0 if neural else None, detail="per call, one thread"),
    ]
    return rows, scores["accuracy"]


def _verdicts_neural(judge: ThreadNetJudge, run: ThreadRun) -> np.ndarray:
    """Return the neural judge's probabilities after every cycle of ``run`` (batched)."""
    prefixes = [run.evidence.prefix(k + 1) for k in range(len(run.evidence.time))]
    scalars, windows = batch(prefixes)
    with torch.inference_mode():
        return torch.softmax(judge.model(scalars, windows) / judge.temperature, dim=1).numpy()


def _verdicts_rule(rule: ThreadRule, run: ThreadRun) -> np.ndarray:
    return _probabilities(rule, [run.evidence.prefix(k + 1) for k in range(len(run.evidence.time))])


def first_verdict(probs: np.ndarray) -> tuple[int, ThreadState] | None:
    """Return the first cycle with a confident verdict other than turning, and the verdict."""
    for k, row in enumerate(probs):
        best = int(row.argmax())
        if THREAD_STATES[best] is not ThreadState.TURNING and row[best] >= DECLARE_CONFIDENCE:
            return k, THREAD_STATES[best]
    return None


def _truth(run: ThreadRun) -> ThreadState | None:
    if run.seized:
        return ThreadState.SEIZED
    if run.fault == FaultKind.STRIPPED.value:
        return ThreadState.STRIPPED
    return None


def _earliness_rows(condition: str, neural: ThreadNetJudge, runs: Sequence[ThreadRun]) -> list[BenchRow]:
    """Return when each judge first declares seized / stripped, the ratio, and wrong first verdicts."""
    rule = ThreadRule()
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        seen = [{"neural": first_verdict(_verdicts_neural(neural, run)),
                 "rule": first_verdict(_verdicts_rule(rule, run))} for run in runs]
    finally:
        torch.set_num_threads(threads)
    rows: list[BenchRow] = []
    for fault in (ThreadState.SEIZED, ThreadState.STRIPPED):
        times: dict[str, list[float]] = {"neural": [], "rule": []}
        for run, verdicts in zip(runs, seen, strict=True):
            if _truth(run) is not fault:
                continue
            if all(v is not None and v[1] is fault for v in verdicts.values()):
                for name, v in verdicts.items():
                    assert v is not None
                    times[name].append(run.evidence.time[v[0]])
        for name, values in times.items():
            mean = float(np.mean(values)) if values else float("nan")
            rows.append(BenchRow(f"{fault} declared at", f"{condition} · {name}", mean, "s",
                                 detail=f"spindle time, mean of {len(values)} runs both judges declared"))
        ratio = float(np.mean(times["neural"]) / np.mean(times["rule"])) if times["rule"] else float("nan")
        rows.append(BenchRow(f"{fault} neural / rule time", condition, ratio, "×", EARLIER,
                             detail="≤ 0.7: at least 30% sooner"))
    for name in ("neural", "rule"):
        count = sum(v[name] is not None and v[name][1] is not _final(run, _truth(run))  # type: ignore[index]
                    for run, v in zip(runs, seen, strict=True))
        rows.append(BenchRow("wrong first verdict", f"{condition} · {name}", count / max(len(runs), 1) * 100,
                             "%", 1.0 if name == "neural" else None,
                             detail=f"{count}/{len(runs)} runs stopped on a wrong state"))
    return rows


def _final(run: ThreadRun, truth: ThreadState | None) -> ThreadState:
    """Return the verdict a run should end on: its fault, cross-threaded, or free."""
    if truth is not None:
        return truth
    if run.fault == FaultKind.CROSS_THREADED.value:
        return ThreadState.CROSS_THREADED
    return ThreadState.FREE


def thread_state_rows(n: int, seed: int, progress: Progress) -> list[BenchRow]:
    """Return the rows of every condition and judge on ``n // 4`` fresh runs per condition."""
    neural = load_thread_net()
    judges: dict[str, ThreadJudge] = {"neural": neural, "rule": ThreadRule()}
    rows: list[BenchRow] = []
    runs_wanted = max(n // SAMPLES_PER_RUN, 12)
    for condition, (randomisation, shift) in CONDITIONS.items():
        runs = cached(runs_wanted, seed + shift, randomisation, progress).runs
        samples = samples_of(runs, seed + shift)
        accuracy: dict[str, float] = {}
        for name, judge in judges.items():
            made, accuracy[name] = _accuracy_rows(condition, name, judge, samples, name == "neural")
            rows.extend(made)
        rows.extend(_earliness_rows(condition, neural, runs))
        gain = (accuracy["neural"] - accuracy["rule"]) * 100
        target = 0.0 if condition == "randomised" else None
        rows.append(BenchRow("neural − rule", condition, gain, "points", target, True, "accuracy"))
    return rows

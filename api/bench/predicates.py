"""``unfasten bench predicates``: each grounding on a freshly generated held-out set, neural beside geometric.

Two conditions: ``nominal`` (the scenario noise) and ``randomised`` (×3 depth noise, clutter,
lighting). One row per predicate, grounding and metric: accuracy, per-class recall, ECE,
abstention rate (confidence below the predicate's threshold) and inference ms per call. The
entries of :data:`PREDICATE_BENCHES` name, per model, the function that makes its rows; each
generates its own held-out data with a seed its training never used.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

from api.bench.bench_row import BenchRow
from api.bench.report import BenchReport, Progress

TITLE = "bench predicates · held-out simulator data, neural vs geometric grounding"
TARGETS = (
    "targets: contact state ≥ 99.5% accuracy, ECE ≤ 0.02 (paper's thresholds 77.8%); target-clear ≥ 99.5%, "
    "falsely clear ≤ 0.1%; fastener detector AP75 ≥ 99% (paper's YOLOv5 97.78%); thread state ≥ 99% recall "
    "on seized / stripped / cross-threaded, seized and stripped declared ≥ 30% sooner than the rule; "
    "inference ≤ 3 ms per call; "
    "neural beats geometric (classical) on the randomised condition"
)

RowMaker = Callable[[int, int, Progress], list[BenchRow]]
# model name → "module:function" taking (held-out samples, seed, progress) and returning its rows
PREDICATE_BENCHES: dict[str, str] = {
    "contact-state": "api.bench.contact_state_bench:contact_state_rows",
    "target-clear": "api.bench.target_clear_bench:target_clear_rows",
    "fastener-detector": "api.bench.fastener_detector_bench:fastener_detector_rows",
    "thread-state": "api.bench.thread_state_bench:thread_state_rows",
}


def run_predicates_bench(
    n: int = 400, seed: int = 1000, progress: Progress = lambda _: None, only: str | None = None
) -> BenchReport:
    """Run every registered predicate bench (or ``only`` one) on ``n`` held-out samples of ``seed``."""
    rows: list[BenchRow] = []
    for name, entry in PREDICATE_BENCHES.items():
        if only is not None and name != only:
            continue
        module, function = entry.split(":")
        maker: RowMaker = getattr(importlib.import_module(module), function)
        progress(f"{name}: {n} held-out samples, seed {seed}")
        rows.extend(maker(n, seed, progress))
    return BenchReport("predicates", TITLE, tuple(rows), TARGETS, seed=seed, trials=n)

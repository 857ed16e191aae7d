"""The decision-replay bench: every golden trace re-decided, cold and warm, in steps per second.

A reviewer who changes a threshold, a model or the domain replays the golden traces
(docs/replay.md) and needs the answer in well under a second per run. One
:class:`~api.replay.DecisionReplayer` replays them all: its first pass loads the groundings'
models and opens the template store (what one ``unfasten replay TRACE`` pays each time), the
later passes are what CI's replay of every golden and a learning round's promotion check
(which replays them with a candidate model) pay per step.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from api.bench.bench_row import BenchRow
from api.bench.report import BenchReport, Progress
from api.golden import GOLDEN_DIR, golden_traces, read_golden
from api.replay import DecisionReplayer

TITLE = "unfasten bench replay (decision replay of the golden traces, no physics)"
STEPS_PER_S = 200.0  # decision replay, warm
TARGETS = f"target: ≥ {STEPS_PER_S:.0f} steps/s re-deciding recorded runs; every golden trace the same"


def run_replay_bench(
    passes: int = 3, directory: Path = GOLDEN_DIR, progress: Progress | None = None
) -> BenchReport:
    """Replay every golden trace ``passes`` times with one replayer; report cold and warm steps/s."""
    runs = [read_golden(path) for path in golden_traces(directory)]
    replayer = DecisionReplayer()
    rates: list[float] = []
    same = steps = 0
    for k in range(max(passes, 2)):
        if progress is not None:
            progress(f"pass {k + 1}: {len(runs)} golden traces")
        start, steps, same = time.perf_counter(), 0, 0
        for trace, record in runs:
            result = replayer.replay(trace, record)
            steps += len(result.trace.steps)
            same += result.same
        rates.append(steps / max(time.perf_counter() - start, 1e-9))
    case = f"{len(runs)} golden traces, {steps} steps"
    rows = (
        BenchRow("decision replay, cold", case, rates[0], "steps/s",
                 detail="first pass: loads the groundings' models and opens the template store"),
        BenchRow("decision replay, warm", case, statistics.median(rates[1:]), "steps/s", STEPS_PER_S,
                 at_least=True, detail=f"median of {len(rates) - 1} later pass(es) with the same replayer"),
        BenchRow("golden traces the same", case, float(same), "traces", float(len(runs)), at_least=True,
                 detail="the last pass's decisions against each recorded run"),
    )
    return BenchReport("replay", TITLE, rows, TARGETS, trials=len(runs) * len(rates))

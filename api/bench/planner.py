"""The planner bench: per-replan latency of each engine over scripted rollouts, one process.

Each engine plans the same packs (1, 16, 64, 128, 256 fasteners, same seed; mixed
screws and nuts of several sizes, so several tool groups, with obstacles and
faults) through the whole replan loop against the scripted test-double cell;
every replan's latency is recorded. *Cold*: the templates start empty, as a new
process without a cache folder pays them. *Warm*: the same rollout again in a
new loop whose template store holds what the cold run solved, as a new process
with the persistent store (``planner/template_store.py``) starts. The memory
row is the peak Python allocation of one warm replan (tracemalloc, on states
sampled from the rollout). The baseline is fast-downward on the whole pack in
one call (no decomposition), timed on states sampled from the same rollouts;
plan lengths are compared with it on the initial state.
"""

from __future__ import annotations

import statistics
import tracemalloc
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from api.bench.bench_row import BenchRow
from api.bench.percentile import percentile
from api.bench.report import BenchReport, Progress
from api.run_program import replan_loop
from domain.observation import Observation
from domain.state import State
from planner.engines import ENGINES, validate
from planner.pack_planner import PackPlanner, Signature, Template
from planner.problem_builder import DomainModel, done_goal, initial_facts, pack_objects
from planner.replan_loop import LoopConfig
from predicates.grounding import SENSED_BY, ground
from sim.doubles.scripted_cell import ScriptedCell

BASELINE = "fast-downward (whole pack)"
TITLE = "unfasten bench planner (per-replan latency over a scripted rollout)"
TARGETS = (
    "targets: every first plan valid and no longer than the baseline's (fast-downward, whole pack); "
    "warm replan median ≤ 1 ms at 64 and ≤ 5 ms at 256 fasteners, warm p95 ≤ 10 ms"
)
MEDIAN = "median replan latency"
P95 = "p95 replan latency"
WARM_MEDIAN = "warm median replan latency"
WARM_P95 = "warm p95 replan latency"
MEMORY = "memory per warm replan"
COLD = "cold plan latency"
MEDIAN_TARGETS = {64: 1.0, 256: 5.0}  # ms, warm median by pack size
P95_TARGET = 10.0  # ms, warm
MEMORY_SAMPLES = 8
TIMED = "plans timed"
LENGTH = "plan length"
VALID = "plan valid"
SPEEDUP = "speed-up vs baseline"


@dataclass(frozen=True)
class _Timing:
    """What one engine measured on one pack, before it becomes rows."""

    median_ms: float
    p95_ms: float
    cold_ms: float
    replans: int
    plan_length: int
    valid: bool
    warm_median_ms: float | None = None
    warm_p95_ms: float | None = None
    memory_kib: float | None = None


def case(fasteners: int, engine: str) -> str:
    """Return the case label of an engine on a pack of ``fasteners``."""
    return f"{fasteners} fasteners · {engine}"


def _recording_grounder(states: list[State]) -> Callable[[Observation], State]:
    def grounder(obs: Observation) -> State:
        state = ground(obs)
        states.append(state)
        return state

    return grounder


def run_planner_bench(
    sizes: Sequence[int] = (1, 16, 64, 128, 256),
    engines: Sequence[str] = tuple(ENGINES),
    seed: int = 7,
    baseline_samples: int = 6,
    progress: Progress | None = None,
) -> BenchReport:
    """Run every engine on every pack size; the baseline's rows come last for each size."""
    model = DomainModel()
    rows: list[BenchRow] = []
    for n in sizes:
        states: list[State] = []
        initial = ground(ScriptedCell.random_pack(n, seed).initial_observation())
        baseline_planner = PackPlanner(model, SENSED_BY, "fast-downward", monolithic=True)
        base_first = baseline_planner.plan(initial)
        base_len = len(base_first.plan)
        timings = []
        for engine in engines:
            if progress:
                progress(case(n, engine))
            timings.append((engine, _engine_timing(model, n, engine, seed, states, initial)))
        sample = states[:: max(1, len(states) // baseline_samples)][:baseline_samples]
        if progress:
            progress(case(n, BASELINE))
        times = [base_first.seconds * 1000.0] + [baseline_planner.plan(s).seconds * 1000.0 for s in sample]
        base_median = statistics.median(times)
        for engine, timing in timings:
            speedup = round(base_median / timing.median_ms, 1) if timing.median_ms else 0.0
            rows += _rows(case(n, engine), timing, base_len, speedup)
        base = _Timing(
            round(base_median, 2),
            round(percentile(times, 0.95), 2),
            round(times[0], 2),
            len(times),
            base_len,
            _valid(model, initial, base_first.plan),
        )
        rows += _rows(case(n, BASELINE), base, base_len, 1.0)
    return BenchReport(
        "planner", TITLE, tuple(rows), TARGETS, seed=seed, trials=len(sizes) * len(engines)
    )


def _engine_timing(
    model: DomainModel, n: int, engine: str, seed: int, states: list[State], initial: State
) -> _Timing:
    config = LoopConfig(engine=engine, seed=seed)
    templates: dict[Signature, Template] = {}  # cold, as a new process without a cache folder
    cold = replan_loop(
        ScriptedCell.random_pack(n, seed), config, grounder=_recording_grounder(states), model=model,
        templates=templates,
    ).run()
    latencies = [s.plan_ms for s in cold.steps]
    # warm: a new loop (no segments composed yet) on the templates the cold run stored
    again = replan_loop(ScriptedCell.random_pack(n, seed), config, model=model, templates=templates)
    warm = [s.plan_ms for s in again.run().steps]
    first = PackPlanner(model, SENSED_BY, engine).plan(initial)
    return _Timing(
        round(statistics.median(latencies), 3),
        round(percentile(latencies, 0.95), 3),
        round(cold.steps[0].plan_ms, 2),
        len(latencies),
        len(first.plan),
        _valid(model, initial, first.plan),
        round(statistics.median(warm), 3),
        round(percentile(warm, 0.95), 3),
        _peak_kib(model, engine, templates, states),
    )


def _peak_kib(
    model: DomainModel, engine: str, templates: dict[Signature, Template], states: Sequence[State]
) -> float:
    """Return the largest peak allocation of one warm replan over states sampled from the rollout."""
    planner = PackPlanner(model, SENSED_BY, engine, templates=templates)
    sample = states[:: max(1, len(states) // MEMORY_SAMPLES)][:MEMORY_SAMPLES]
    for state in sample:  # compose every segment once: a replan in a running loop finds them
        planner.plan(state)
    peaks = []
    for state in sample:
        tracemalloc.start()
        try:
            planner.plan(state)
            peaks.append(tracemalloc.get_traced_memory()[1])
        finally:
            tracemalloc.stop()
    return round(max(peaks, default=0) / 1024.0, 1)


def _rows(label: str, t: _Timing, base_len: int, speedup: float) -> list[BenchRow]:
    n = int(label.split()[0])
    rows = [
        BenchRow(MEDIAN, label, t.median_ms, "ms", detail=f"cold templates, over {t.replans} plans"),
        BenchRow(P95, label, t.p95_ms, "ms", detail="cold templates"),
    ]
    if t.warm_median_ms is not None and t.warm_p95_ms is not None:
        rows += [
            BenchRow(
                WARM_MEDIAN, label, t.warm_median_ms, "ms", MEDIAN_TARGETS.get(n), detail="stored templates"
            ),
            BenchRow(WARM_P95, label, t.warm_p95_ms, "ms", P95_TARGET, detail="stored templates"),
        ]
    if t.memory_kib is not None:
        rows.append(BenchRow(MEMORY, label, t.memory_kib, "KiB", detail="peak allocation (tracemalloc)"))
    return rows + [
        BenchRow(COLD, label, t.cold_ms, "ms", detail="the first plan"),
        BenchRow(TIMED, label, t.replans, "plans"),
        BenchRow(LENGTH, label, t.plan_length, "actions", base_len, detail="from the initial state"),
        BenchRow(VALID, label, float(t.valid), "", 1.0, at_least=True, detail="unified-planning validator"),
        BenchRow(SPEEDUP, label, speedup, "×", detail="baseline median / median (cold)"),
    ]


def _valid(model: DomainModel, state: State, plan: Sequence[object]) -> bool:
    """Validate the pack plan with unified-planning's validator on the whole problem."""
    facts = initial_facts(state, SENSED_BY)
    problem = model.build(facts, pack_objects(state), done_goal(state.fasteners))
    return validate(problem, plan) == ""  # type: ignore[arg-type]

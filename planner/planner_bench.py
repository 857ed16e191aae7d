"""The planner benchmark: per-replan latency of each engine over scripted rollouts, one process.

Each engine plans the same packs (1, 16, 64 fasteners, same seed) through the
whole replan loop against the scripted test-double cell; every replan's latency
is recorded. The baseline is fast-downward on the whole pack in one call
(no decomposition), timed on states sampled from the same rollouts; plan
lengths are compared with it on the initial state.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass

from domain.observation import Observation
from domain.state import State
from planner.engines import ENGINES, validate
from planner.pack_planner import PackPlanner
from planner.problem_builder import DomainModel, done_goal, initial_facts, pack_objects
from planner.replan_loop import LoopConfig, ReplanLoop
from predicates.grounding import SENSED_BY, ground
from sim.doubles.scripted_cell import ScriptedCell

BASELINE = "fast-downward (whole pack)"


@dataclass(frozen=True)
class BenchRow:
    """One line of the planner benchmark table."""

    fasteners: int
    engine: str
    median_ms: float
    p95_ms: float
    plan_length: int
    valid: bool
    replans: int
    cold_ms: float
    baseline_length: int
    speedup_vs_baseline: float

    def as_dict(self) -> dict[str, object]:
        """Return the row as a JSON-ready dict."""
        return asdict(self)


def percentile(values: Sequence[float], q: float) -> float:
    """Return the q-quantile (0..1) by nearest rank."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, max(0, round(q * (len(ordered) - 1))))]


def _recording_grounder(states: list[State]) -> Callable[[Observation], State]:
    def grounder(obs: Observation) -> State:
        state = ground(obs)
        states.append(state)
        return state

    return grounder


def run_benchmark(
    sizes: Sequence[int] = (1, 16, 64),
    engines: Sequence[str] = tuple(ENGINES),
    seed: int = 7,
    baseline_samples: int = 6,
    progress: Callable[[str], None] | None = None,
) -> list[BenchRow]:
    """Run every engine on every pack size; return rows with the baseline last for each size."""
    model = DomainModel()
    rows: list[BenchRow] = []
    for n in sizes:
        states: list[State] = []
        initial = ground(ScriptedCell.random_pack(n, seed).initial_observation())
        baseline_planner = PackPlanner(model, SENSED_BY, "fast-downward", monolithic=True)
        base_first = baseline_planner.plan(initial)
        engine_rows = []
        for engine in engines:
            if progress:
                progress(f"{n} fasteners · {engine}")
            engine_rows.append(_engine_row(model, n, engine, seed, states, initial, len(base_first.plan)))
        sample = states[:: max(1, len(states) // baseline_samples)][:baseline_samples]
        if progress:
            progress(f"{n} fasteners · {BASELINE}")
        times = [base_first.seconds * 1000.0] + [baseline_planner.plan(s).seconds * 1000.0 for s in sample]
        base_median = statistics.median(times)
        for row in engine_rows:
            rows.append(_with_speedup(row, base_median))
        rows.append(
            BenchRow(
                n,
                BASELINE,
                round(base_median, 2),
                round(percentile(times, 0.95), 2),
                len(base_first.plan),
                _valid(model, initial, base_first.plan),
                len(times),
                round(times[0], 2),
                len(base_first.plan),
                1.0,
            )
        )
    return rows


def _engine_row(
    model: DomainModel, n: int, engine: str, seed: int, states: list[State], initial: State, base_len: int
) -> BenchRow:
    cell = ScriptedCell.random_pack(n, seed)
    loop = ReplanLoop(
        cell, _recording_grounder(states), SENSED_BY, LoopConfig(engine=engine, seed=seed), model
    )
    trace = loop.run()
    latencies = [s.plan_ms for s in trace.steps]
    first = PackPlanner(model, SENSED_BY, engine).plan(initial)
    return BenchRow(
        n,
        engine,
        round(statistics.median(latencies), 3),
        round(percentile(latencies, 0.95), 3),
        len(first.plan),
        _valid(model, initial, first.plan),
        len(latencies),
        round(trace.steps[0].plan_ms, 2),
        base_len,
        0.0,
    )


def _with_speedup(row: BenchRow, base_median: float) -> BenchRow:
    data = row.as_dict()
    data["speedup_vs_baseline"] = round(base_median / row.median_ms, 1) if row.median_ms else 0.0
    return BenchRow(**data)  # type: ignore[arg-type]


def _valid(model: DomainModel, state: State, plan: Sequence[object]) -> bool:
    """Validate the pack plan with unified-planning's validator on the whole problem."""
    facts = initial_facts(state, SENSED_BY)
    problem = model.build(facts, pack_objects(state), done_goal(state.fasteners))
    return validate(problem, plan) == ""  # type: ignore[arg-type]

"""The worker-scaling bench: the same small campaign on 1 and then 2 pool workers, and the speed-up.

Each pass gets a fresh SQLite store (nothing is skipped) and warm workers (the spawn and the import
of the simulator are paid before the clock starts), so the ratio is the campaign loop's own scaling.
On a machine whose cores are busy with other work the ratio says more about the machine: the
report gives the load average beside it, and each pass's CPU share (the workers' CPU seconds over
wall seconds × workers; near 1 when every worker had a core of its own) and a pure-CPU probe's
speed-up on the same worker counts, the ceiling this machine allows at the moment.
"""

from __future__ import annotations

import multiprocessing
import os
import resource
import tempfile
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from api.bench.bench_row import BenchRow
from api.bench.report import BenchReport, Progress
from api.campaign.pool_backend import PoolBackend
from api.campaign.results_store import open_store
from api.campaign.runner import CampaignOutcome, run_campaign
from api.campaign.tasks import CampaignTask, generated_scenarios, seed_range, tasks_for
from sim.pack_generator import PackRecipe

TARGET_SPEEDUP = 1.8  # 2 workers against 1, on 2 free cores
PROBE_LOOPS = 20_000_000  # pure-Python additions per probe unit, about a second on a free core
TARGETS = f"target: ≥ {TARGET_SPEEDUP}× fasteners/min on 2 workers against 1 (2 free cores)"


def scaling_tasks(
    packs: int, fasteners: tuple[int, int], seeds: int, grounding: str, family_seed: int = 0
) -> list[CampaignTask]:
    """Return the bench's task set: ``packs`` small generated packs × ``seeds``."""
    worlds = generated_scenarios(packs, family_seed, PackRecipe(fasteners=fasteners))
    return tasks_for(worlds, seed_range(seeds), grounding)


def run_scaling_bench(
    packs: int = 6,
    fasteners: tuple[int, int] = (3, 3),
    seeds: int = 1,
    grounding: str = "neural",
    workers: Sequence[int] = (1, 2),
    progress: Progress | None = None,
) -> BenchReport:
    """Run the task set once per worker count; report each throughput and the last against the first."""
    tasks = scaling_tasks(packs, fasteners, seeds, grounding)
    outcomes, shares = [], []
    for count in workers:
        if progress is not None:
            progress(f"{len(tasks)} tasks on {count} worker(s)")
        outcome, share = _pass(tasks, count)
        outcomes.append(outcome)
        shares.append(share)
    rows = [
        BenchRow(
            "throughput",
            f"{count} worker(s)",
            round(o.fasteners_per_minute, 2),
            "fasteners/min",
            detail=f"{o.fasteners} fasteners in {o.wall_seconds:.1f} s, {o.failed} failed, "
            f"CPU share {share:.2f} per worker",
        )
        for count, o, share in zip(workers, outcomes, shares, strict=True)
    ]
    base = outcomes[0].fasteners_per_minute
    ratio = outcomes[-1].fasteners_per_minute / base if base > 0 else 0.0
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    probe = machine_speedup(workers[0], workers[-1])
    rows.append(
        BenchRow(
            "machine speed-up",
            f"{workers[-1]} vs {workers[0]} CPU-bound probe process(es)",
            round(probe, 3),
            "×",
            detail="what this machine gives a pure-CPU loop right now: the ceiling of the campaign's ratio",
        )
    )
    rows.append(
        BenchRow(
            "speed-up",
            f"{workers[-1]} vs {workers[0]} worker(s)",
            round(ratio, 3),
            "×",
            TARGET_SPEEDUP,
            at_least=True,
            detail=f"{os.cpu_count()} CPUs, load average {load} before the last pass",
        )
    )
    title = f"bench campaign · {len(tasks)} tasks ({packs} generated packs × {seeds} seed(s)) · {grounding}"
    return BenchReport("campaign", title, tuple(rows), TARGETS, seed=0, trials=len(tasks))


def _pass(tasks: list[CampaignTask], workers: int) -> tuple[CampaignOutcome, float]:
    """Run ``tasks`` on ``workers`` warm pool workers into a throw-away store; return the CPU share too."""
    with tempfile.TemporaryDirectory(prefix="unfasten-scaling-") as folder:
        store = open_store(f"sqlite:///{Path(folder) / 'campaign.sqlite'}")
        cpu, clock = _children_cpu(), time.perf_counter()
        backend = PoolBackend(workers)
        backend.warm()
        try:
            outcome = run_campaign(tasks, store, backend, campaign=f"scaling-{workers}")
        finally:
            store.engine.dispose()
        # the workers have exited (the runner closed the pool), so their CPU time is counted
        share = (_children_cpu() - cpu) / ((time.perf_counter() - clock) * workers)
        return outcome, share


def machine_speedup(few: int, many: int) -> float:
    """Return how much faster ``many`` spawned processes do ``many`` probe units than ``few`` do."""

    def timed(workers: int) -> float:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            list(pool.map(_spin, [1] * workers))  # start the processes before the clock
            clock = time.perf_counter()
            list(pool.map(_spin, [PROBE_LOOPS] * many))
            return time.perf_counter() - clock

    return timed(few) / timed(many)


def _spin(loops: int) -> int:
    """Burn CPU: the probe's unit of work."""
    total = 0
    for k in range(loops):
        total += k
    return total


def _children_cpu() -> float:
    """Return the user + system CPU seconds of this process's exited children."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime

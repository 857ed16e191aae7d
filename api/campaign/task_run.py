"""The task function every backend runs: one scenario and seed on the simulator, facts back.

It is a module-level function of plain, picklable data in and out, so the process pool (spawn) and
Ray run the very same code. The simulator and the planner load inside it: importing this module
costs nothing, and a worker pays for them once, on its first task.
"""

from __future__ import annotations

import os
import signal
import socket
import time
from pathlib import Path
from typing import TYPE_CHECKING

from api.campaign.fastener_facts import TaskResult
from api.campaign.tasks import CampaignTask

if TYPE_CHECKING:
    from api.run_program import RunResult

# torch and BLAS would each take every core per worker; W workers on W cores want one thread each
THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")


def run_task(task: CampaignTask) -> TaskResult:
    """Run ``task`` on the PyBullet cell with its groundings; return the run's end and fastener facts."""
    from api.campaign.fastener_facts import Perception, facts_of  # the simulator and planner load here
    from api.perception_audit import truth_misjudgments
    from api.run_program import run_scenario

    check_models(task)
    scenario = task.scenario()
    started = time.time()
    clock = time.perf_counter()
    result = run_scenario(scenario, task.seed, grounding=task.grounding)
    trace = result.trace
    if task.records:
        keep(task, result)
    return TaskResult(
        key=task.key,
        run_status=trace.status.value,
        message=trace.message,
        steps=len(trace.steps),
        replans=trace.replans,
        sim_seconds=trace.sim_seconds,
        wall_seconds=time.perf_counter() - clock,
        worker=worker_name(),
        started_at=started,
        facts=facts_of(scenario, result),
        perception=Perception(
            misjudgments=trace.misjudgments,
            truth_misjudgments=len(truth_misjudgments(trace, result.truths)),
            disagreements=trace.disagreements,
            sensing_actions=trace.sensing_actions,
        ),
    )


def check_models(task: CampaignTask) -> None:
    """Raise :class:`CampaignError` when this worker's weights are not the ones the task was made with.

    A Ray node with other weights, or a learning round that promoted a model while the campaign ran,
    would store a run of other models under the task's key.
    """
    from api.run_header import models_fingerprint
    from domain.errors import CampaignError

    here = models_fingerprint(task.grounding)
    if here != task.models:
        differ = sorted((set(here.split(",")) ^ set(task.models.split(","))) - {""})
        raise CampaignError(
            f"this worker's models are not the campaign's ({', '.join(differ)} differ): "
            "install the same weights on every worker, or start the campaign again"
        )


def keep(task: CampaignTask, result: RunResult) -> None:
    """Write the run's trace and, beside it, its record into the task's records folder."""
    from api.trace_summary import write_trace
    from planner.run_record import record_path

    folder = Path(task.records)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / task.record_name
    write_trace(result.trace, path)
    if result.record is not None:
        result.record.write(record_path(path))


def worker_name() -> str:
    """Return ``host:pid`` of the process running a task."""
    return f"{socket.gethostname()}:{os.getpid()}"


def prepare_worker() -> None:
    """Set up a pool worker: one compute thread, and Ctrl-C left to the parent (it stops cleanly)."""
    for name in THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def warm_worker(seconds: float = 0.0) -> str:
    """Import the run program (and hold the worker ``seconds``), so timing starts on warm workers."""
    import api.run_program  # noqa: F401  (the import is the point)

    time.sleep(seconds)
    return worker_name()

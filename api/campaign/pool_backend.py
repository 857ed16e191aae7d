"""The local backend: a ``ProcessPoolExecutor`` whose workers are spawned, never forked.

pybullet and torch keep threads and native state that a ``fork`` after they load would copy half
alive, so workers start from a fresh interpreter (``spawn``, or ``forkserver``). A worker that dies
breaks the pool: every task then in flight comes back ``crashed`` (the runner retries it) and the
next submit starts a fresh pool. Finished tasks were already handed back, and stored.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from api.campaign.backends import Finished
from api.campaign.fastener_facts import TaskResult
from api.campaign.task_run import prepare_worker, run_task, warm_worker
from api.campaign.tasks import CampaignTask
from domain.errors import CampaignError

CONTEXTS = ("spawn", "forkserver")


class PoolBackend:
    """Tasks on ``workers`` local processes."""

    name = "pool"

    def __init__(self, workers: int, context: str = "spawn") -> None:
        if context not in CONTEXTS:
            raise CampaignError(f"start method {context!r} is not one of {', '.join(CONTEXTS)}")
        self.slots = workers
        self._context = multiprocessing.get_context(context)
        self._pool: ProcessPoolExecutor | None = None
        self._futures: dict[Future[TaskResult], CampaignTask] = {}

    def warm(self, seconds: float = 1.0) -> None:
        """Start every worker and load the run program in it (before a timed campaign)."""
        pool = self._ensure()
        for done in [pool.submit(warm_worker, seconds) for _ in range(self.slots)]:
            done.result()

    def submit(self, task: CampaignTask) -> None:
        """Start ``task`` on the pool (a fresh one if a worker died)."""
        try:
            future = self._ensure().submit(run_task, task)
        except BrokenProcessPool:  # a worker died since the last task came back
            self._drop_broken_pool()
            future = self._ensure().submit(run_task, task)
        self._futures[future] = task

    def wait(self, timeout: float) -> list[Finished]:
        """Return the tasks finished within ``timeout`` seconds."""
        if not self._futures:
            return []
        done, _ = wait(list(self._futures), timeout=timeout, return_when=FIRST_COMPLETED)
        return [self._finished(future) for future in done]

    def running(self) -> int:
        """Return how many submitted tasks are not handed back yet."""
        return len(self._futures)

    def close(self, abandon: bool = False) -> None:
        """Shut the pool down; ``abandon`` terminates the workers and their running tasks."""
        if self._pool is None:
            return
        if abandon:
            # concurrent.futures offers no way to stop a running call; its processes are the handle
            for process in list(getattr(self._pool, "_processes", {}).values()):
                process.terminate()
        self._pool.shutdown(wait=True, cancel_futures=True)
        self._pool = None
        self._futures.clear()

    def _ensure(self) -> ProcessPoolExecutor:
        if self._pool is None:
            self._pool = ProcessPoolExecutor(self.slots, mp_context=self._context, initializer=prepare_worker)
        return self._pool

    def _finished(self, future: Future[TaskResult]) -> Finished:
        task = self._futures.pop(future)
        try:
            return Finished(task, future.result())
        except BrokenProcessPool as exc:
            self._drop_broken_pool()
            return Finished(task, error=f"worker died: {exc}", crashed=True)
        except Exception as exc:  # the task raised: store why, a rerun tries it again
            return Finished(task, error=f"{type(exc).__name__}: {exc}")

    def _drop_broken_pool(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None

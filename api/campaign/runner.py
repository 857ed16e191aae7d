"""The campaign loop: skip what is stored, keep the backend's slots full, store each task as it ends.

Ctrl-C stops submitting and lets the running tasks finish (and be stored); a second Ctrl-C abandons
them. Nothing finished is lost either way: every task is one transaction of the store the moment it
comes back. A task whose worker died is tried again ``retries`` times, then stored as failed.
"""

from __future__ import annotations

import signal
import threading
import time
from collections import Counter, deque
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from types import FrameType
from typing import Protocol

from api.campaign.backends import Backend, Finished
from api.campaign.fastener_facts import TaskResult
from api.campaign.results_store import CampaignStore
from api.campaign.tasks import CampaignTask

POLL_SECONDS = 0.5  # how often the loop looks at Ctrl-C while waiting for a task


class CampaignProgress(Protocol):
    """Is told what the campaign does (a progress bar, a log, nothing)."""

    def start(self, total: int, skipped: int) -> None:
        """Announce the start: ``total`` tasks, ``skipped`` of them already stored."""
        ...

    def finished(self, task: CampaignTask, result: TaskResult | None, error: str) -> None:
        """Take one task back, with its result or the error that stands in for it."""
        ...

    def note(self, text: str) -> None:
        """Tell the operator something (stopping, retrying)."""
        ...


class SilentProgress:
    """A progress sink that says nothing."""

    def start(self, total: int, skipped: int) -> None:
        """Ignore the start."""

    def finished(self, task: CampaignTask, result: TaskResult | None, error: str) -> None:
        """Ignore a finished task."""

    def note(self, text: str) -> None:
        """Ignore a note."""


@dataclass(frozen=True)
class CampaignOutcome:
    """What one invocation did: tasks skipped, done and failed, fasteners run, wall time."""

    total: int
    skipped: int
    done: int
    failed: int
    fasteners: int
    false_removals: int
    wall_seconds: float
    interrupted: bool

    @property
    def fasteners_per_minute(self) -> float:
        """Return this invocation's throughput (fasteners finished per wall minute)."""
        return 60.0 * self.fasteners / self.wall_seconds if self.wall_seconds > 0 else 0.0


class CampaignRunner:
    """Runs tasks on a backend into a store."""

    def __init__(
        self,
        store: CampaignStore,
        backend: Backend,
        campaign: str = "campaign",
        progress: CampaignProgress | None = None,
        retries: int = 1,
    ) -> None:
        self.store = store
        self.backend = backend
        self.campaign = campaign
        self.progress = progress or SilentProgress()
        self.retries = retries
        self._interrupts = 0

    def run(self, tasks: Sequence[CampaignTask]) -> CampaignOutcome:
        """Run every task not stored as done; return what this invocation did."""
        self._interrupts = 0
        unique = list({t.key: t for t in tasks}.values())
        stored = self.store.done_keys([t.key for t in unique])
        # largest first: the last tasks to finish are short ones, so no worker idles long at the end
        todo = deque(sorted((t for t in unique if t.key not in stored), key=lambda t: -t.fasteners))
        self.progress.start(len(unique), len(unique) - len(todo))
        tally: Counter[str] = Counter()
        tries: Counter[str] = Counter()
        clock = time.perf_counter()
        clean = False
        try:
            with self._catch_interrupts():
                self._drain(todo, tally, tries)
            clean = self._interrupts < 2
        finally:
            self.backend.close(abandon=not clean)  # an error or a second Ctrl-C stops the workers
        return CampaignOutcome(
            total=len(unique),
            skipped=len(stored),
            done=tally["done"],
            failed=tally["failed"],
            fasteners=tally["fasteners"],
            false_removals=tally["false"],
            wall_seconds=time.perf_counter() - clock,
            interrupted=self._interrupts > 0,
        )

    def _drain(self, todo: deque[CampaignTask], tally: Counter[str], tries: Counter[str]) -> None:
        """Keep the backend's slots full and take what comes back, until done or stopped."""
        told = False
        while (todo or self.backend.running()) and self._interrupts < 2:
            if self._interrupts and not told:
                told = True
                self.progress.note(
                    f"stopping: {self.backend.running()} running task(s) finish and are stored; "
                    "Ctrl-C again to abandon them"
                )
                todo.clear()
            while todo and self.backend.running() < self.backend.slots:
                self.backend.submit(todo.popleft())
            for finished in self.backend.wait(POLL_SECONDS):
                self._take(finished, todo, tally, tries)

    def _take(
        self, finished: Finished, todo: deque[CampaignTask], tally: Counter[str], tries: Counter[str]
    ) -> None:
        """Store a finished task, or put a crashed one back in line while it has retries left."""
        task, result = finished.task, finished.result
        if result is not None:
            self.store.save(self.campaign, task, result)
            tally.update(
                done=1, fasteners=len(result.facts), false=sum(f.false_removal for f in result.facts)
            )
        elif finished.crashed and tries[task.key] < self.retries and not self._interrupts:
            tries[task.key] += 1
            self.progress.note(f"{task.scenario_name} seed {task.seed}: {finished.error}; trying again")
            todo.appendleft(task)
            return
        else:
            self.store.save_failure(self.campaign, task, finished.error)
            tally.update(failed=1)
        self.progress.finished(task, result, finished.error)

    @contextmanager
    def _catch_interrupts(self) -> Iterator[None]:
        """Count Ctrl-C instead of raising it mid-transaction (main thread only)."""
        if threading.current_thread() is not threading.main_thread():
            yield
            return

        def count(signum: int, frame: FrameType | None) -> None:
            self._interrupts += 1

        previous = signal.signal(signal.SIGINT, count)
        try:
            yield
        finally:
            signal.signal(signal.SIGINT, previous)


def run_campaign(
    tasks: Sequence[CampaignTask],
    store: CampaignStore,
    backend: Backend,
    progress: CampaignProgress | None = None,
    campaign: str = "campaign",
) -> CampaignOutcome:
    """Run ``tasks`` on ``backend`` into ``store`` (skipping those stored as done)."""
    return CampaignRunner(store, backend, campaign, progress).run(tasks)

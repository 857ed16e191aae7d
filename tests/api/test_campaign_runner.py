"""The campaign loop on a fake backend: skips stored tasks, stores each as it ends, stops on Ctrl-C."""

from __future__ import annotations

import os
import signal
from collections.abc import Callable
from pathlib import Path

import pytest
from campaign_fakes import fact, library_tasks, result

from api.campaign.backends import Finished
from api.campaign.results_store import FAILED, CampaignStore, open_store
from api.campaign.runner import CampaignRunner
from api.campaign.tasks import CampaignTask


class FakeBackend:
    """Finishes one task per wait, in submission order; ``behave`` may turn a task into a failure."""

    name = "fake"

    def __init__(self, slots: int = 2, behave: Callable[[CampaignTask, int], Finished] | None = None) -> None:
        self.slots = slots
        self.behave = behave or (lambda task, n: Finished(task, result(task, fact())))
        self.queue: list[CampaignTask] = []
        self.submitted: list[str] = []
        self.closed: bool | None = None

    def submit(self, task: CampaignTask) -> None:
        self.queue.append(task)
        self.submitted.append(task.scenario_name)

    def wait(self, timeout: float) -> list[Finished]:
        task = self.queue.pop(0)
        return [self.behave(task, self.submitted.count(task.scenario_name))]

    def running(self) -> int:
        return len(self.queue)

    def close(self, abandon: bool = False) -> None:
        self.closed = abandon


@pytest.fixture
def store(tmp_path: Path) -> CampaignStore:
    return open_store(f"sqlite:///{tmp_path / 'c.sqlite'}")


def test_every_task_is_stored_and_a_rerun_skips_them(store: CampaignStore) -> None:
    tasks = library_tasks("m10_single", "m10_seized", seeds=2)
    first = CampaignRunner(store, FakeBackend()).run(tasks + tasks[:1])  # a duplicate runs once
    assert (first.total, first.done, first.skipped, first.fasteners, first.interrupted) == (4, 4, 0, 4, False)
    backend = FakeBackend()
    again = CampaignRunner(store, backend).run(tasks)
    assert (again.done, again.skipped, backend.submitted, backend.closed) == (0, 4, [], False)


def test_a_crashed_task_is_tried_again_then_stored_as_failed(store: CampaignStore) -> None:
    tasks = library_tasks("m10_single", "m10_seized")

    def crash_seized(task: CampaignTask, tries: int) -> Finished:
        if task.scenario_name == "m10_seized":
            return Finished(task, error="worker died", crashed=True)
        return Finished(task, result(task, fact()))

    backend = FakeBackend(behave=crash_seized)
    outcome = CampaignRunner(store, backend, retries=1).run(tasks)
    assert (outcome.done, outcome.failed) == (1, 1)
    assert backend.submitted.count("m10_seized") == 2
    assert {t.scenario: t.status for t in store.rows().tasks}["m10_seized"] == FAILED
    assert store.done_keys([t.key for t in tasks]) == {tasks[0].key}  # a rerun tries the failed one


def test_ctrl_c_lets_running_tasks_finish_and_submits_no_more(store: CampaignStore) -> None:
    tasks = library_tasks("m10_single", "m10_seized", "m10_stripped", "m10_missing")

    def interrupt_once(task: CampaignTask, tries: int) -> Finished:
        if task.scenario_name == tasks[0].scenario_name:
            os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C while the first task is running
        return Finished(task, result(task, fact()))

    backend = FakeBackend(slots=2, behave=interrupt_once)
    outcome = CampaignRunner(store, backend).run(tasks)
    assert outcome.interrupted and backend.closed is False
    assert outcome.done == 2 == len(backend.submitted)  # the two in flight finished and were stored
    assert len(store.done_keys([t.key for t in tasks])) == 2
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler

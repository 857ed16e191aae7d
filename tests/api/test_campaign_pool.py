"""The process-pool backend: a worker killed mid-task comes back crashed; the next task gets a fresh pool."""

from __future__ import annotations

import os
import signal
import time

import pytest
from campaign_fakes import library_tasks

from api.campaign.backends import Finished
from api.campaign.pool_backend import PoolBackend
from domain.errors import CampaignError

pytestmark = pytest.mark.slow


def test_a_killed_worker_loses_its_task_only_and_the_pool_recovers() -> None:
    (task,) = library_tasks("m10_single")
    backend = PoolBackend(1)
    try:
        backend.warm(0.0)
        backend.submit(task)
        pids = list(getattr(backend._pool, "_processes", {}))
        assert pids
        time.sleep(0.5)
        os.kill(pids[0], signal.SIGKILL)
        (crashed,) = _wait_one(backend)
        assert crashed.crashed and crashed.result is None and "worker died" in crashed.error
        backend.submit(task)  # a fresh pool
        (done,) = _wait_one(backend)
        assert done.result is not None and done.result.key == task.key
        assert [f.outcome for f in done.result.facts] == ["removed"]
    finally:
        backend.close(abandon=True)


def test_fork_is_refused() -> None:
    with pytest.raises(CampaignError, match="start method"):
        PoolBackend(1, "fork")


def _wait_one(backend: PoolBackend) -> list[Finished]:
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        finished = backend.wait(1.0)
        if finished:
            return finished
    raise AssertionError("no task came back within 120 s")

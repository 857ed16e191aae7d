"""A process that ended but was not reaped (a zombie) is dead, though ``kill(pid, 0)`` still works.

The run watchdog and the orphan reaper ask :func:`api.process_liveness.alive`; a service killed
with SIGKILL stays a zombie until its parent waits for it, and its runs must stop at once.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator
from types import SimpleNamespace

import pytest

from api.process_liveness import alive, process_state
from api.run_execution import StepRecorder
from domain.errors import RunEndedError

pytestmark = pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs a procfs")


@pytest.fixture
def zombie() -> Iterator[int]:
    """Yield the pid of a child that has exited and is not reaped yet; reap it afterwards."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    deadline = time.monotonic() + 30
    while process_state(child.pid) != "Z":  # Popen reaps only in poll() or wait()
        assert time.monotonic() < deadline, "the child did not exit"
        time.sleep(0.01)
    yield child.pid
    child.wait()


def test_a_zombie_answers_kill_zero_but_is_not_alive(zombie: int) -> None:
    os.kill(zombie, 0)  # the old test: it succeeds on a zombie
    assert not alive(zombie)


def test_a_living_process_is_alive_and_a_reaped_one_is_not() -> None:
    assert alive(os.getpid()) and process_state(os.getpid()) in {"R", "S"}
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    assert not alive(child.pid)


def test_the_watchdog_ends_a_run_process_whose_service_is_a_zombie(zombie: int) -> None:
    watched = subprocess.run(
        [sys.executable, "-c", f"from api.run_execution import _watch; _watch({zombie})"],
        timeout=120,
        check=False,
    )
    assert watched.returncode == 3


def test_no_step_is_committed_once_the_service_is_a_zombie(zombie: int) -> None:
    commits: list[object] = []
    store = SimpleNamespace(commit_step=lambda run_id, commit: commits.append(commit))
    step = SimpleNamespace(
        index=0,
        action="(locate s1)",
        fastener="s1",
        outcome="succeeded",
        outcome_reason="",
        replan_cause=None,
        model_dump=lambda mode: {"index": 0},
    )
    telemetry = SimpleNamespace(images={}, series={})
    StepRecorder(store, "r1").on_step(None, step, telemetry)  # type: ignore[arg-type]
    assert len(commits) == 1
    with pytest.raises(RunEndedError, match="service process ended"):
        StepRecorder(store, "r1", service_pid=zombie).on_step(None, step, telemetry)  # type: ignore[arg-type]
    assert len(commits) == 1

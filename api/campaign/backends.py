"""Where a campaign's tasks run: the backend protocol, and the choice between pool and Ray.

Both backends run :func:`~api.campaign.task_run.run_task` and hand finished tasks back one by one,
so the runner can store each the moment it is done. ``slots`` is how many tasks a backend wants in
flight: the runner submits no more, so a Ctrl-C or a dead worker concerns only those.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from api.campaign.fastener_facts import TaskResult
from api.campaign.tasks import CampaignTask


@dataclass(frozen=True)
class Finished:
    """A task back from a backend: its result, or why there is none (``crashed``: its worker died)."""

    task: CampaignTask
    result: TaskResult | None = None
    error: str = ""
    crashed: bool = False


class Backend(Protocol):
    """Runs tasks somewhere and hands them back as they finish."""

    name: str
    slots: int

    def submit(self, task: CampaignTask) -> None:
        """Start ``task``."""
        ...

    def wait(self, timeout: float) -> list[Finished]:
        """Return the tasks that finished within ``timeout`` seconds (maybe none)."""
        ...

    def running(self) -> int:
        """Return how many submitted tasks have not been handed back."""
        ...

    def close(self, abandon: bool = False) -> None:
        """Release the workers; ``abandon`` stops the running tasks instead of letting them end."""
        ...


def make_backend(workers: int, ray_address: str | None = None, context: str = "spawn") -> Backend:
    """Return a Ray backend when ``ray_address`` is given (``auto``: local), else a process pool.

    Raises :class:`~domain.errors.CampaignError` when the Ray cluster cannot be reached.
    """
    if ray_address:
        from api.campaign.ray_backend import RayBackend  # ray loads only when asked for

        return RayBackend(ray_address, workers)
    from api.campaign.pool_backend import PoolBackend

    return PoolBackend(workers, context)

"""The cluster backend: the same task function as a Ray remote task, one CPU each.

``auto`` starts a local Ray instance with ``workers`` CPUs (or joins the one ``ray start`` left on
this machine); any other address joins that cluster, whose nodes must have unfasten installed. Ray
retries a task whose worker died once by itself; a task that still has no result comes back
``crashed``, and tasks finished before were handed back, and stored, already.
"""

from __future__ import annotations

import logging
import socket
from typing import Any
from urllib.parse import urlsplit

from api.campaign.backends import Finished
from api.campaign.task_run import THREAD_VARIABLES, run_task
from api.campaign.tasks import CampaignTask
from domain.errors import CampaignError

AUTO = "auto"
PROBE_SECONDS = 3.0  # Ray retries an unreachable head for minutes; a TCP probe answers at once


class RayBackend:
    """Tasks on a Ray cluster."""

    name = "ray"

    def __init__(self, address: str, workers: int) -> None:
        import ray

        self._ray = ray
        self._owns = not ray.is_initialized()
        if self._owns:
            _connect(ray, address, workers)
        self.slots = max(workers, int(ray.cluster_resources().get("CPU", workers)))
        one_thread = {"env_vars": {name: "1" for name in THREAD_VARIABLES}}
        self._remote = ray.remote(num_cpus=1, max_retries=1, runtime_env=one_thread)(run_task)
        self._refs: dict[Any, CampaignTask] = {}

    def submit(self, task: CampaignTask) -> None:
        """Start ``task`` as a remote task."""
        self._refs[self._remote.remote(task)] = task

    def wait(self, timeout: float) -> list[Finished]:
        """Return the tasks finished within ``timeout`` seconds."""
        if not self._refs:
            return []
        ready, _ = self._ray.wait(list(self._refs), num_returns=1, timeout=timeout)
        return [self._finished(ref) for ref in ready]

    def running(self) -> int:
        """Return how many submitted tasks are not handed back yet."""
        return len(self._refs)

    def close(self, abandon: bool = False) -> None:
        """Cancel what runs when abandoning; disconnect (and stop a Ray instance this backend started)."""
        if abandon:
            for ref in self._refs:
                self._ray.cancel(ref, force=True)
        self._refs.clear()
        if self._owns:
            self._ray.shutdown()

    def _finished(self, ref: Any) -> Finished:
        exceptions = self._ray.exceptions
        task = self._refs.pop(ref)
        try:
            return Finished(task, self._ray.get(ref))
        except (
            exceptions.WorkerCrashedError,
            exceptions.NodeDiedError,
            exceptions.LocalRayletDiedError,
        ) as exc:
            return Finished(task, error=f"worker died: {type(exc).__name__}", crashed=True)
        except exceptions.RayTaskError as exc:  # the task raised: store why, a rerun tries it again
            cause = exc.cause if exc.cause is not None else exc
            return Finished(task, error=f"{type(cause).__name__}: {cause}")
        except exceptions.RayError as exc:
            return Finished(task, error=f"{type(exc).__name__}: {exc}", crashed=True)


def _connect(ray: Any, address: str, workers: int) -> None:
    """Start or join the cluster; raise :class:`CampaignError` when it cannot be reached."""
    quiet: dict[str, Any] = {"include_dashboard": False, "logging_level": logging.WARNING}
    try:
        if address == AUTO:
            try:
                ray.init(num_cpus=workers, **quiet)
            except ValueError:  # a cluster of `ray start` is running here: join it as it is
                ray.init(**quiet)
        else:
            _probe(address)
            ray.init(address=address, **quiet)
    except (ConnectionError, RuntimeError, ValueError, TimeoutError) as exc:
        if ray.is_initialized():
            ray.shutdown()
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise CampaignError(f"cannot reach the Ray cluster at {address!r}: {first}") from exc


def _probe(address: str) -> None:
    """Raise :class:`CampaignError` unless something listens at the cluster's ``host:port``."""
    parts = urlsplit(address if "://" in address else f"ray://{address}")
    try:
        host, port = parts.hostname, parts.port
    except ValueError as exc:
        raise CampaignError(
            f"not a Ray address: {address!r} (want HOST:PORT, ray://HOST:PORT or auto)"
        ) from exc
    if not host or port is None:
        raise CampaignError(f"not a Ray address: {address!r} (want HOST:PORT, ray://HOST:PORT or auto)")
    try:
        socket.create_connection((host, port), timeout=PROBE_SECONDS).close()
    except OSError as exc:
        raise CampaignError(f"cannot reach the Ray cluster at {address!r}: {exc.strerror or exc}") from exc

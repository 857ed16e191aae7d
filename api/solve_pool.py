"""Solves in worker processes: isolated, killed at a hard deadline, under a memory cap.

A PDDL request is parsed, compiled, grounded, written, solved, validated and explained in one
worker process of a :class:`SolvePool`. Each worker is a fresh interpreter (the ``spawn``
context), so it has its own unified-planning environment: expression walkers and their caches
are never shared between concurrent requests. Each runs in its own process group under
``RLIMIT_AS`` (``resource.setrlimit``), with ``PYTHONHASHSEED`` fixed so that the same request
gives the same plan in every worker and every run.

The parent never blocks its event loop: the worker's pipe is a reader of the loop, and a job
is one ``(fn, args)`` message out and ``phase`` messages then one answer back. At the deadline
(the request's time limit + a margin), when the client leaves (the awaiting task is
cancelled) or when the worker dies, its process group is killed (an engine's own subprocess
with it) and a replacement is started; the request gets :class:`~domain.errors.PlanningLimitError`
naming the phase it was in. Past ``queue`` waiting requests, new ones get
:class:`~domain.errors.PlannerBusyError`. :func:`run_isolated` is the same for one call without
an event loop (the ``plan`` command).
"""

from __future__ import annotations

import asyncio
import contextlib
import importlib
import multiprocessing
import os
import resource
import signal
import threading
import time
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from typing import Any

from domain.errors import PlannerBusyError, PlanningLimitError, UnfastenError

_CONTEXT = multiprocessing.get_context("spawn")
HASH_SEED = "0"  # fixed in every worker: set and dict orders inside unified-planning repeat
PRELOAD = ("api.plan_jobs",)  # imported before a worker says it is ready
START_SECONDS = 120.0  # a cold worker imports unified-planning and the engines; on a busy machine, slowly
Message = tuple[str, Any]


@dataclass
class WorkerState:
    """What a job function gets besides its arguments: a phase reporter and per-worker caches."""

    conn: Connection
    memo: dict[str, Any] = field(default_factory=dict)

    def phase(self, name: str) -> None:
        """Tell the parent what the job is doing now (for a deadline's message)."""
        self.conn.send(("phase", name))


Job = Callable[..., Any]  # called as fn(WorkerState, *args) in the worker; must be importable


@dataclass(frozen=True)
class _Portable:
    """An UnfastenError taken apart to cross the pipe (custom ``__init__`` defeats pickling)."""

    cls: type[UnfastenError]
    message: str
    attributes: dict[str, Any]

    @classmethod
    def of(cls, error: UnfastenError) -> _Portable:
        return cls(type(error), str(error), dict(vars(error)))

    def rebuilt(self) -> UnfastenError:
        error = self.cls.__new__(self.cls)
        Exception.__init__(error, self.message)
        vars(error).update(self.attributes)
        return error


def worker_main(
    jobs: Connection, conn: Connection, memory_bytes: int | None, preload: tuple[str, ...]
) -> None:
    """Import ``preload``, then serve ``jobs`` until they close; phases and answers go to ``conn``."""
    os.setsid()  # one process group: a kill takes an engine's subprocess with it
    threading.Thread(target=_exit_with_parent, args=(os.getppid(),), daemon=True).start()
    if memory_bytes:
        resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
    for module in preload:
        importlib.import_module(module)
    state = WorkerState(conn)
    conn.send(("ready", os.getpid()))
    while True:
        try:
            fn, args = jobs.recv()
        except (EOFError, OSError):
            return
        try:
            conn.send(("done", fn(state, *args)))
        except UnfastenError as error:
            conn.send(("error", _Portable.of(error)))
        except MemoryError:
            conn.send(("memory", None))
            return  # the heap may be in any state: the parent starts a fresh worker
        except Exception as error:  # noqa: BLE001 - a fault of the job, reported to the parent
            conn.send(("crash", f"{type(error).__name__}: {str(error)[:500]}"))


def _exit_with_parent(parent: int) -> None:
    """Kill this worker's process group once its parent is gone (killed, not shut down)."""
    while os.getppid() == parent:
        time.sleep(1.0)
    os.killpg(0, signal.SIGKILL)


@contextlib.contextmanager
def _hash_seed() -> Iterator[None]:
    """Start children with the fixed hash seed (spawn copies the environment at start)."""
    before = os.environ.get("PYTHONHASHSEED")
    os.environ["PYTHONHASHSEED"] = HASH_SEED
    try:
        yield
    finally:
        if before is None:
            os.environ.pop("PYTHONHASHSEED", None)
        else:
            os.environ["PYTHONHASHSEED"] = before


class _Worker:
    """One worker process and the parent's end of its pipe."""

    def __init__(self, memory_bytes: int | None) -> None:
        # two one-way pipes: the loop may make the fd it watches non-blocking (uvloop does), and
        # the job pipe must stay blocking for a large request
        self.conn, answers = _CONTEXT.Pipe(duplex=False)
        jobs, self.outbox = _CONTEXT.Pipe(duplex=False)
        with _hash_seed():
            self.process = _CONTEXT.Process(
                target=worker_main, args=(jobs, answers, memory_bytes, PRELOAD), daemon=False
            )  # not daemonic: engines without a native timeout run in a child of the worker
            self.process.start()
        jobs.close()
        answers.close()
        self.ready = False
        self.phase = "starting"

    def kill(self) -> None:
        """Kill the worker's process group and reap it."""
        pid = self.process.pid
        if pid is not None:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(pid, signal.SIGKILL)
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)  # before setsid ran, the group is not yet its own
        self.process.join(timeout=5)
        self.conn.close()
        self.outbox.close()

    def deliver(self, message: Message) -> tuple[bool, Any]:
        """Handle one message; return (finished, answer) and raise the job's error."""
        kind, payload = message
        if kind == "phase":
            self.phase = str(payload)
            return False, None
        if kind == "ready":
            self.ready = True
            return False, None
        if kind == "done":
            return True, payload
        if kind == "error":
            raise payload.rebuilt()
        if kind == "memory":
            raise self.limit("memory")
        if kind == "died":
            raise self.limit("memory", died=True)
        raise RuntimeError(f"planner worker failed while {self.phase}: {payload}")

    def limit(self, what: str, seconds: float | None = None, died: bool = False) -> PlanningLimitError:
        """Return the error of a job stopped by its time or memory limit."""
        if what == "time":
            message = f"time limit reached while {self.phase} (hard deadline {seconds:g} s)"
        elif died:
            message = f"the planner worker died while {self.phase} (memory cap or crash)"
        else:
            message = f"memory limit reached while {self.phase}"
        return PlanningLimitError(what, self.phase, message)

    def receive_sync(self, timeout: float) -> Message | None:
        """Return the next message, or None if none came within ``timeout`` seconds."""
        if not self.conn.poll(max(timeout, 0.0)):
            return None
        os.set_blocking(self.conn.fileno(), True)
        try:
            message: Message = self.conn.recv()
        except (EOFError, OSError):
            return ("died", None)
        return message

    async def receive(self, timeout: float) -> Message | None:
        """Await the next message on the event loop; None after ``timeout`` seconds."""
        loop = asyncio.get_running_loop()
        arrived: asyncio.Future[Message] = loop.create_future()
        fd = self.conn.fileno()

        def readable() -> None:
            loop.remove_reader(fd)
            if arrived.done():
                return
            os.set_blocking(fd, True)  # the whole message: the worker writes it at once
            try:
                arrived.set_result(self.conn.recv())
            except (EOFError, OSError):
                arrived.set_result(("died", None))

        loop.add_reader(fd, readable)
        try:
            return await asyncio.wait_for(arrived, max(timeout, 0.0))
        except TimeoutError:
            return None
        finally:
            loop.remove_reader(fd)


class SolvePool:
    """Up to ``workers`` worker processes (started on first use) and a bounded wait queue.

    The pool is not bound to one event loop: waiters are futures of their own loop, so one
    pool may serve several apps (the tests share one).
    """

    def __init__(self, workers: int, queue: int, memory_mb: int | None, margin: float) -> None:
        self.size = workers
        self.queue = queue
        self.margin = margin
        self.memory_bytes = memory_mb * 1024 * 1024 if memory_mb else None
        self._idle: list[_Worker] = []
        self._started = 0
        self._waiters: deque[asyncio.Future[_Worker]] = deque()
        self._pending = 0
        self.replaced = 0

    @property
    def pending(self) -> int:
        """Return the requests running or waiting for a worker."""
        return self._pending

    async def run(self, time_limit: float, fn: Job, *args: Any) -> Any:
        """Return ``fn(state, *args)`` run in a worker within ``time_limit`` + the margin."""
        if self._pending >= self.size + self.queue:
            raise PlannerBusyError(f"all {self.size} planner workers are busy and {self.queue} requests wait")
        self._pending += 1
        try:
            worker = await self._acquire()
            healthy = False
            try:
                answer = await self._call(worker, time_limit + self.margin, fn, args)
                healthy = True
                return answer
            except PlanningLimitError:
                raise
            except UnfastenError:
                healthy = True  # the job's own fault (bad PDDL, …): the worker is fine
                raise
            finally:
                self._release(worker if healthy else self._replace(worker))
        finally:
            self._pending -= 1

    async def _acquire(self) -> _Worker:
        while self._started < self.size:  # the first request starts them all: they warm up together
            self._started += 1
            self._idle.append(_Worker(self.memory_bytes))
        if self._idle:
            return self._pick()
        waiter: asyncio.Future[_Worker] = asyncio.get_running_loop().create_future()
        self._waiters.append(waiter)
        try:
            return await waiter
        except asyncio.CancelledError:
            if waiter.done() and not waiter.cancelled():
                self._release(waiter.result())  # handed over as the waiter gave up
            raise

    def _pick(self) -> _Worker:
        """Take an idle worker, one that finished starting if there is one."""
        for index, worker in enumerate(self._idle):
            if not worker.ready and worker.conn.poll(0):
                try:
                    worker.deliver(worker.receive_sync(0) or ("phase", worker.phase))
                except PlanningLimitError:  # it died while starting: start another
                    self._idle[index] = self._replace(worker)
                    continue
            if worker.ready:
                return self._idle.pop(index)
        return self._idle.pop(0)

    def _release(self, worker: _Worker) -> None:
        """Hand ``worker`` to the oldest waiter still waiting, or put it back."""
        while self._waiters:
            waiter = self._waiters.popleft()
            if not waiter.done():
                waiter.get_loop().call_soon_threadsafe(self._hand, waiter, worker)
                return
        self._idle.append(worker)

    def _hand(self, waiter: asyncio.Future[_Worker], worker: _Worker) -> None:
        if waiter.done():
            self._release(worker)
        else:
            waiter.set_result(worker)

    async def _call(self, worker: _Worker, deadline: float, fn: Job, args: tuple[Any, ...]) -> Any:
        started = time.monotonic() + START_SECONDS
        while not worker.ready:
            message = await worker.receive(started - time.monotonic())
            if message is None:
                raise worker.limit("time", START_SECONDS)
            worker.deliver(message)
        worker.phase = "starting the job"
        await asyncio.to_thread(worker.outbox.send, (fn, args))
        end = time.monotonic() + deadline
        while True:
            message = await worker.receive(end - time.monotonic())
            if message is None:
                raise worker.limit("time", deadline)
            finished, answer = worker.deliver(message)
            if finished:
                return answer

    def _replace(self, worker: _Worker) -> _Worker:
        worker.kill()
        self.replaced += 1
        return _Worker(self.memory_bytes)

    def close(self) -> None:
        """Kill every idle worker (busy ones are killed by their cancelled requests)."""
        for worker in self._idle:
            worker.kill()
        self._started -= len(self._idle)
        self._idle.clear()


def run_isolated(time_limit: float, memory_mb: int | None, fn: Job, *args: Any) -> Any:
    """Run ``fn(state, *args)`` in a fresh worker process, killed at ``time_limit`` seconds."""
    worker = _Worker(memory_mb * 1024 * 1024 if memory_mb else None)
    try:
        end = time.monotonic() + START_SECONDS
        while not worker.ready:
            message = worker.receive_sync(end - time.monotonic())
            if message is None:
                raise worker.limit("time", START_SECONDS)
            worker.deliver(message)
        worker.outbox.send((fn, args))
        end = time.monotonic() + time_limit
        while True:
            message = worker.receive_sync(end - time.monotonic())
            if message is None:
                raise worker.limit("time", time_limit)
            finished, answer = worker.deliver(message)
            if finished:
                return answer
    finally:
        worker.kill()

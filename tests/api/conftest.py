"""Fixtures of the service tests: a migrated store on SQLite and, marked ``postgres``, PostgreSQL."""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path

import httpx
import pytest
import uvicorn
from fastapi import FastAPI
from sqlalchemy import Engine

from api.bench.bench_database import bench_database
from api.main import create_app
from api.run_program import RunProgram
from api.settings import Settings
from api.solve_pool import SolvePool
from api.storage.database import make_engine, upgrade
from api.storage.run_store import RunStore
from domain.errors import BenchError

POOL_SETTINGS = frozenset(
    {"planner_workers", "planner_queue", "planner_memory_mb", "planner_deadline_margin"}
)


def sqlite_url(directory: Path) -> str:
    return f"sqlite:///{directory / 'unfasten.db'}"


@pytest.fixture
def postgres_url() -> Iterator[str]:
    """Create a throw-away PostgreSQL database and drop it after the test."""
    with ExitStack() as stack:
        try:
            url = stack.enter_context(bench_database("postgres"))
        except BenchError as error:
            pytest.skip(f"{error}")
        yield url


@pytest.fixture(params=["sqlite", pytest.param("postgres", marks=pytest.mark.postgres)])
def database_url(request: pytest.FixtureRequest, tmp_path: Path) -> str:
    """Yield a URL of an empty database of each kind."""
    if request.param == "sqlite":
        return sqlite_url(tmp_path)
    return str(request.getfixturevalue("postgres_url"))


@pytest.fixture
def engine(database_url: str) -> Iterator[Engine]:
    """Return a migrated engine."""
    engine = make_engine(database_url)
    upgrade(engine)
    yield engine
    engine.dispose()


@pytest.fixture
def store(engine: Engine) -> RunStore:
    return RunStore(engine)


@contextmanager
def serve_in_thread(app: FastAPI) -> Iterator[str]:
    """Run ``app`` on a free loopback port until the block ends; yield the base URL."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="on")
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        if not thread.is_alive() or time.monotonic() > deadline:
            raise RuntimeError("test server did not start")
        time.sleep(0.02)
    try:
        yield f"http://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        thread.join(timeout=30)
        sock.close()


def settings_for(directory: Path, **overrides: object) -> Settings:
    """Return settings with a SQLite store in ``directory``, quick heartbeats and the scripted cell."""
    values: dict[str, object] = {
        "database_url": sqlite_url(directory),
        "heartbeat_seconds": 0.5,
        "executor": "scripted",
        "run_isolation": "thread",  # test programs are closures: they cannot cross into a child process
        **overrides,
    }
    return Settings(**values)  # type: ignore[arg-type]


@contextmanager
def client_for(app: FastAPI) -> Iterator[httpx.Client]:
    """Serve ``app`` on loopback and yield an httpx client for it."""
    with serve_in_thread(app) as base, httpx.Client(base_url=base, timeout=60.0) as client:
        yield client


@pytest.fixture(scope="session")
def solve_pool() -> Iterator[SolvePool]:
    """One pool of planner workers for every app of the session (a cold worker takes seconds)."""
    pool = SolvePool(workers=2, queue=16, memory_mb=2048, margin=5.0)
    yield pool
    pool.close()


@pytest.fixture
def make_client(tmp_path: Path, solve_pool: SolvePool) -> Iterator[Callable[..., httpx.Client]]:
    """Return a factory: settings overrides (and a run program) in, a client of a live app out.

    The apps share the session's solve pool unless the overrides configure a pool of their own.
    """
    stack = ExitStack()
    made = iter(range(1000))

    def make(program: RunProgram | None = None, **overrides: object) -> httpx.Client:
        folder = tmp_path / f"app{next(made)}"
        folder.mkdir()
        shared = None if POOL_SETTINGS & set(overrides) else solve_pool
        app = create_app(settings_for(folder, **overrides), program, shared)
        return stack.enter_context(client_for(app))

    with stack:
        yield make


@pytest.fixture
def client(make_client: Callable[..., httpx.Client]) -> httpx.Client:
    """Return a client of a live app with default settings and a SQLite store."""
    return make_client()


@pytest.fixture(scope="module", params=["sqlite", pytest.param("postgres", marks=pytest.mark.postgres)])
def fuzz_base_url(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory, solve_pool: SolvePool
) -> Iterator[str]:
    """Serve one app per store kind for a whole fuzzing module, with a short planner cap."""
    folder = tmp_path_factory.mktemp("fuzz")
    overrides: dict[str, object] = {"planner_time_limit": 2.0, "max_queued_runs": 8}
    with ExitStack() as stack:
        if request.param == "postgres":
            try:
                overrides["database_url"] = stack.enter_context(bench_database("postgres"))
            except BenchError as error:
                pytest.skip(f"{error}")
        app = create_app(settings_for(folder, **overrides), solve_pool=solve_pool)
        base = stack.enter_context(serve_in_thread(app))
        yield base


@pytest.fixture(scope="module")
def module_client(tmp_path_factory: pytest.TempPathFactory, solve_pool: SolvePool) -> Iterator[httpx.Client]:
    """Return a client of one live app shared by a test module (generous planner cap)."""
    folder = tmp_path_factory.mktemp("module")
    app = create_app(settings_for(folder, planner_time_limit=60.0), solve_pool=solve_pool)
    with client_for(app) as client:
        yield client

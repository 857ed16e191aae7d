"""The app factory: settings in, a FastAPI app out (store migrated, orphans recovered, workers up).

This is the composition root of the service: it builds the store, the plan service, the
solve pool (PDDL requests in worker processes, ``api/solve_pool.py``) and the run worker and
hands each what it needs.
"""

from __future__ import annotations

import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi

from api import offline_docs, problem_details
from api.body_limit import BodyLimit
from api.input_hygiene import RefuseNul
from api.plan_service import PlanService
from api.rate_limit import RateLimiter
from api.routes import plans, runs, traces, viewer
from api.run_program import CELLS, ReplanProgram, RunProgram
from api.run_worker import RunWorker, make_owner, recover_orphans
from api.schemas.problems import problem_media_type
from api.security_headers import SecurityHeaders
from api.settings import Settings
from api.solve_pool import SolvePool
from api.storage.database import make_engine, upgrade
from api.storage.run_store import RunStore
from domain.errors import lookup

log = logging.getLogger("unfasten.api")
DESCRIPTION = (
    "Plans for PDDL problems and battery-pack disassembly states (validated, explained), and runs of "
    "scenarios through the neurosymbolic replan loop with durable traces and live events."
)


def create_app(
    settings: Settings | None = None, program: RunProgram | None = None, solve_pool: SolvePool | None = None
) -> FastAPI:
    """Return the service app; ``program`` replaces what a run executes, ``solve_pool`` is shared (tests)."""
    settings = settings or Settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        async with _service(app, settings, program, solve_pool):
            yield

    app = FastAPI(
        title="unfasten", version="0.1.0", description=DESCRIPTION, lifespan=lifespan,
        docs_url=None, redoc_url=None,
    )
    app.state.settings = settings
    app.state.plan_rate = (
        RateLimiter(settings.plan_rate_limit, settings.plan_rate_burst) if settings.plan_rate_limit else None
    )
    problem_details.install(app)
    offline_docs.install(app)
    for router in (plans.router, runs.router, traces.router, viewer.router):
        app.include_router(router)

    @app.get("/healthz", tags=["health"])
    async def health() -> dict[str, str]:
        """Return ok when the service is up (on the event loop: no thread to wait for)."""
        return {"status": "ok"}

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            schema = get_openapi(
                title=app.title, version=app.version, description=app.description, routes=app.routes
            )
            app.openapi_schema = problem_media_type(schema)
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
    app.add_middleware(BodyLimit, max_bytes=settings.max_request_bytes)
    app.add_middleware(RefuseNul)
    app.add_middleware(SecurityHeaders)
    return app


@asynccontextmanager
async def _service(
    app: FastAPI, settings: Settings, program: RunProgram | None, shared_pool: SolvePool | None
) -> AsyncIterator[None]:
    """Open the store, recover orphaned runs, start the run worker and solve pool; shut down on exit."""
    engine = make_engine(settings.database_url)
    if settings.migrate_on_start:
        upgrade(engine)
    store = RunStore(engine)
    owner = make_owner()
    recovered = recover_orphans(store, owner, settings.heartbeat_seconds)
    if recovered:
        log.warning("marked %d runs interrupted: %s", len(recovered), ", ".join(recovered))
    worker = RunWorker(
        store,
        program or ReplanProgram(lookup(CELLS, settings.executor, "executor")),
        settings.max_concurrent_runs,
        settings.run_capacity,
        settings.heartbeat_seconds,
        owner,
        settings.database_url if settings.run_isolation == "process" else None,
    )
    app.state.settings = settings
    app.state.store = store
    app.state.worker = worker
    app.state.planner = PlanService(settings.planner_time_limit)
    pool = shared_pool or SolvePool(
        settings.planner_workers,
        settings.planner_queue,
        settings.planner_memory_mb,
        settings.planner_deadline_margin,
    )
    app.state.solve_pool = pool
    try:
        yield
    finally:
        if shared_pool is None:
            pool.close()
        worker.shutdown(wait=True)
        engine.dispose()

"""Dependency aliases for the routes: settings, store, planner, solve pool, worker, key and rate checks.

They are coroutines on purpose: FastAPI runs plain functions in its thread pool, a hop each.
"""

from __future__ import annotations

import hashlib
import secrets
from typing import Annotated

from fastapi import Depends, Request
from fastapi.security import APIKeyHeader

from api.plan_service import PlanService
from api.rate_limit import RateLimiter
from api.run_worker import RunWorker
from api.settings import Settings
from api.solve_pool import SolvePool
from api.storage.run_store import RunStore
from domain.errors import RateLimitedError, UnauthorizedError

_api_key_header = APIKeyHeader(
    name="X-API-Key", auto_error=False, description="required when the service has one"
)


async def get_settings(request: Request) -> Settings:
    """Return the app's settings."""
    settings: Settings = request.app.state.settings
    return settings


async def get_store(request: Request) -> RunStore:
    """Return the app's run store."""
    store: RunStore = request.app.state.store
    return store


async def get_planner(request: Request) -> PlanService:
    """Return the app's plan service."""
    planner: PlanService = request.app.state.planner
    return planner


async def get_solve_pool(request: Request) -> SolvePool:
    """Return the app's pool of planner worker processes."""
    pool: SolvePool = request.app.state.solve_pool
    return pool


async def get_worker(request: Request) -> RunWorker:
    """Return the app's run worker."""
    worker: RunWorker = request.app.state.worker
    return worker


SettingsDep = Annotated[Settings, Depends(get_settings)]
StoreDep = Annotated[RunStore, Depends(get_store)]
PlannerDep = Annotated[PlanService, Depends(get_planner)]
WorkerDep = Annotated[RunWorker, Depends(get_worker)]
SolvePoolDep = Annotated[SolvePool, Depends(get_solve_pool)]


async def require_api_key(
    settings: SettingsDep, key: Annotated[str | None, Depends(_api_key_header)]
) -> None:
    """Refuse a mutating request without the configured API key (401)."""
    if settings.api_key is None:
        return
    expected = settings.api_key.get_secret_value().encode()
    if key is None or not secrets.compare_digest(key.encode(), expected):
        raise UnauthorizedError("a valid X-API-Key header is required")


async def require_read_key(
    settings: SettingsDep, key: Annotated[str | None, Depends(_api_key_header)]
) -> None:
    """Refuse a read without the API key when the service protects reads (UNFASTEN_PROTECT_READS)."""
    if settings.protect_reads:
        await require_api_key(settings, key)


async def limit_plan_rate(
    request: Request, settings: SettingsDep, key: Annotated[str | None, Depends(_api_key_header)]
) -> None:
    """Refuse a plan request above the client's rate (429 with Retry-After; api/rate_limit.py).

    A client is its address, and its key when the service has one (the key was checked
    before this runs): keys a service does not check would let one client pose as many.
    """
    limiter: RateLimiter | None = request.app.state.plan_rate
    if limiter is None:
        return
    client = request.client.host if request.client is not None else "unknown"
    if settings.api_key is not None and key is not None:
        client += " " + hashlib.sha256(key.encode()).hexdigest()[:16]
    wait = limiter.wait(client)
    if wait > 0:
        raise RateLimitedError(
            wait, f"more than {limiter.rate:g} plan requests a second from this client; retry in {wait:.2f} s"
        )


ApiKeyDep = Depends(require_api_key)
ReadKeyDep = Depends(require_read_key)
PlanRateDep = Depends(limit_plan_rate)

"""``POST /v1/plans``: a validated plan with its explanation, for PDDL text or a state.

A PDDL request is solved in a worker process of the solve pool (``api/solve_pool.py``): the
event loop only awaits its answer, a hard deadline and a memory cap bound it, and a client
that disconnects cancels it (its worker is killed and replaced).
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Awaitable
from typing import Annotated, TypeVar

from fastapi import APIRouter, Body, Request, Response
from starlette.concurrency import run_in_threadpool

from api.deps import ApiKeyDep, PlannerDep, PlanRateDep, SolvePoolDep
from api.plan_jobs import plan_pddl_job
from api.schemas.plans import PddlPlanCreate, PlanCreate, PlanPublic
from api.schemas.problems import PROBLEM_RESPONSES
from domain.errors import TemplateMissError

router = APIRouter(prefix="/v1/plans", tags=["plans"])
INLINE_FASTENERS = 64  # above this a warm plan may take long enough to stall the event loop
CLIENT_CLOSED = 499  # nginx's "client closed request": nobody reads it, the log does
T = TypeVar("T")


@router.post(
    "", response_model=PlanPublic, dependencies=[ApiKeyDep, PlanRateDep], responses=PROBLEM_RESPONSES
)
async def create_plan(
    request: Annotated[PlanCreate, Body()], planner: PlannerDep, pool: SolvePoolDep, http: Request
) -> Response:
    """Plan PDDL text or a disassembly state; the plan is validated before it is returned.

    Unsolvable problems and engine time-outs answer 200 with ``solved: false`` and no plan; PDDL
    that cannot be read, or that no installed engine supports, answers 422 naming the fault, as
    does a solve stopped at its hard deadline or memory cap; with every planner worker busy
    and the queue full the answer is 503 with Retry-After, and 429 with Retry-After for a client
    above its rate. The body may leave ``kind`` out: ``domain`` and ``problem`` alone are PDDL.
    """
    if isinstance(request, PddlPlanCreate):
        limit = planner.limit(request.options.time_limit)
        solving = pool.run(limit, plan_pddl_job, request.model_dump_json(), planner.time_cap)
        answer = await _unless_disconnected(http, solving)
        if answer is None:
            return Response(status_code=CLIENT_CLOSED)
        return Response(answer, media_type="application/json")
    if len(request.state.fasteners) > INLINE_FASTENERS:
        public = await run_in_threadpool(planner.plan_state, request)
    else:
        try:  # a warm template cache plans a small pack in about a millisecond: no thread hop for it
            public = planner.plan_state(request, cached_only=True)
        except TemplateMissError:
            public = await run_in_threadpool(planner.plan_state, request)
    # serialised here once: FastAPI would validate the model again before dumping it
    return Response(public.model_dump_json(), media_type="application/json")


async def _unless_disconnected(http: Request, work: Awaitable[T]) -> T | None:
    """Return ``work``'s result, or cancel it and return None when the client disconnects."""
    task = asyncio.ensure_future(work)
    watch = asyncio.ensure_future(_disconnect(http))
    try:
        await asyncio.wait({task, watch}, return_when=asyncio.FIRST_COMPLETED)
    finally:
        watch.cancel()
        if not task.done():
            task.cancel()  # the pool kills the worker and starts another
        with contextlib.suppress(asyncio.CancelledError):
            await watch
        with contextlib.suppress(asyncio.CancelledError):
            await asyncio.wait({task})
    if task.cancelled():
        return None
    return task.result()


async def _disconnect(http: Request) -> None:
    """Return when the server reports that the client went away (the body is read already)."""
    while (await http.receive())["type"] != "http.disconnect":
        pass

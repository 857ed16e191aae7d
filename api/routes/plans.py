"""``POST /v1/plans``: a validated plan with its explanation, for PDDL text or a state."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, Response
from starlette.concurrency import run_in_threadpool

from api.deps import ApiKeyDep, PlannerDep
from api.schemas.plans import PddlPlanCreate, PlanCreate, PlanPublic
from api.schemas.problems import PROBLEM_RESPONSES
from domain.errors import TemplateMissError

router = APIRouter(prefix="/v1/plans", tags=["plans"])
INLINE_FASTENERS = 64  # above this a warm plan may take long enough to stall the event loop


@router.post("", response_model=PlanPublic, dependencies=[ApiKeyDep], responses=PROBLEM_RESPONSES)
async def create_plan(request: Annotated[PlanCreate, Body()], planner: PlannerDep) -> Response:
    """Plan PDDL text or a disassembly state; the plan is validated before it is returned.

    Unsolvable problems and time-outs answer 200 with ``solved: false`` and no plan; PDDL that
    cannot be read, or that no installed engine supports, answers 422 naming the fault.
    """
    if isinstance(request, PddlPlanCreate):
        public = await run_in_threadpool(planner.plan_pddl, request)
    elif len(request.state.fasteners) > INLINE_FASTENERS:
        public = await run_in_threadpool(planner.plan_state, request)
    else:
        try:  # a warm template cache plans a small pack in about a millisecond: no thread hop for it
            public = planner.plan_state(request, cached_only=True)
        except TemplateMissError:
            public = await run_in_threadpool(planner.plan_state, request)
    # serialised here once: FastAPI would validate the model again before dumping it
    return Response(public.model_dump_json(), media_type="application/json")

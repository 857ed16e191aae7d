"""``POST /v1/plans``: a validated plan with its explanation, for PDDL text or a state."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, Response

from api.deps import ApiKeyDep, PlannerDep
from api.schemas.plans import PddlPlanCreate, PlanCreate, PlanPublic
from api.schemas.problems import PROBLEM_RESPONSES

router = APIRouter(prefix="/v1/plans", tags=["plans"])


@router.post("", response_model=PlanPublic, dependencies=[ApiKeyDep], responses=PROBLEM_RESPONSES)
def create_plan(request: Annotated[PlanCreate, Body()], planner: PlannerDep) -> Response:
    """Plan PDDL text or a disassembly state; the plan is validated before it is returned.

    Unsolvable problems and time-outs answer 200 with ``solved: false`` and no plan; PDDL that
    cannot be read, or that no installed engine supports, answers 422 naming the fault.
    """
    is_pddl = isinstance(request, PddlPlanCreate)
    public = planner.plan_pddl(request) if is_pddl else planner.plan_state(request)  # type: ignore[arg-type]
    # serialised here once: FastAPI would validate the model again before dumping it
    return Response(public.model_dump_json(), media_type="application/json")

"""The jobs a solve worker runs (:mod:`api.solve_pool`): a service PDDL request, a CLI plan.

Each is a top-level function ``fn(state, *args)`` so that it pickles by name; what a worker
keeps between jobs (its :class:`~api.plan_service.PlanService`) lives in ``state.memo``.
Arguments and answers are plain data (JSON text, paths, a frozen result) to cross the pipe.
"""

from __future__ import annotations

from pathlib import Path

from api.plan_service import PlanService
from api.schemas.plans import PddlPlanCreate
from api.solve_pool import WorkerState
from planner.engines import SolveResult, solve
from planner.pddl_text import read_pddl_files


def plan_pddl_job(state: WorkerState, request_json: str, time_cap: float) -> str:
    """Answer one ``POST /v1/plans`` PDDL request; return the PlanPublic JSON."""
    service = state.memo.get("service")
    if not isinstance(service, PlanService) or service.time_cap != time_cap:
        service = state.memo["service"] = PlanService(time_cap)
    request = PddlPlanCreate.model_validate_json(request_json)
    return service.plan_pddl(request, state.phase).model_dump_json()


def plan_files_job(
    state: WorkerState, domain: Path, problem: Path, engine: str, time_limit: float
) -> SolveResult:
    """Read and solve a PDDL domain and problem file (the ``plan`` command)."""
    state.phase("parsing")
    parsed = read_pddl_files(domain, problem)
    return solve(parsed, engine, time_limit, state.phase)

"""A worker keeps its plan service between jobs: a repeated domain costs its parse once per worker."""

from __future__ import annotations

import json

from test_plans import DOMAIN_TEXT, ONE_SCREW

from api.plan_jobs import plan_pddl_job
from api.plan_service import PlanService
from api.solve_pool import WorkerState


class Phases:
    """The worker's pipe to its parent, reduced to what a job sends: phase names."""

    def __init__(self) -> None:
        self.sent: list[object] = []

    def send(self, message: object) -> None:
        self.sent.append(message)


def test_a_repeated_domain_is_parsed_once_per_worker() -> None:
    pipe = Phases()
    state = WorkerState(pipe)  # type: ignore[arg-type]
    request = json.dumps({"kind": "pddl", "domain": DOMAIN_TEXT, "problem": ONE_SCREW})
    answers = [json.loads(plan_pddl_job(state, request, 30.0)) for _ in range(3)]
    assert all(a["solved"] for a in answers) and len({tuple(a["plan"]) for a in answers}) == 1
    service = state.memo["service"]
    assert isinstance(service, PlanService) and service.domains.hits == 2
    assert ("phase", "parsing") in pipe.sent

"""Fastener facts and task results made up for campaign tests that run no physics."""

from __future__ import annotations

from api.campaign.fastener_facts import FastenerFact, TaskResult
from api.campaign.tasks import CampaignTask, tasks_for
from sim.scenario import load_scenario


def fact(
    fid: str = "s1",
    outcome: str = "removed",
    fault: str = "none",
    in_bin: bool = True,
    reason: str = "",
    size: str = "M10",
    kind: str = "screw",
    cycle: float = 12.0,
) -> FastenerFact:
    return FastenerFact(
        fastener_id=fid,
        kind=kind,
        size=size,
        plane="+z",
        obstacle=False,
        true_fault=fault,
        true_state="in-bin" if in_bin else "fastened",
        truly_removed=in_bin,
        in_bin=in_bin,
        sound_reachable=fault == "none",
        outcome=outcome,
        reason=reason,
        steps=5,
        replans=1,
        reinserts=0,
        sim_seconds=cycle - 1.0,
        cycle_seconds=cycle,
    )


def result(task: CampaignTask, *facts: FastenerFact, worker: str = "test:1") -> TaskResult:
    return TaskResult(
        key=task.key,
        run_status="completed",
        message="",
        steps=5 * len(facts),
        replans=len(facts),
        sim_seconds=12.0 * len(facts),
        wall_seconds=3.0,
        worker=worker,
        started_at=1_800_000_000.0,
        facts=facts or (fact(),),
    )


def library_tasks(*names: str, seeds: int = 1, grounding: str = "geometric") -> list[CampaignTask]:
    return tasks_for([load_scenario(n) for n in names], list(range(seeds)), grounding)
